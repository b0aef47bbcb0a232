/* cansock.h — the daemon's CAN_RAW socket: kernel filters for our
 * identifiers only, error frames, the receive-queue drop counter
 * (SO_RXQ_OVFL) and kernel receive timestamps (SO_TIMESTAMPNS).  Non-blocking:
 * the event loop reads until cansock_recv() says there is nothing more. */
#ifndef VIBRO_CANSOCK_H
#define VIBRO_CANSOCK_H

#include <net/if.h>
#include <stdbool.h>
#include <stdint.h>
#include <time.h>
#include <linux/can.h>

#define CANSOCK_MAX_FILTERS 64

struct cansock {
	int fd;
	bool fd_mode; /* CAN FD frames enabled (CAN_RAW_FD_FRAMES) */
	char iface[IF_NAMESIZE];
	uint32_t drops; /* kernel's cumulative drop count, last seen */
};

struct cansock_rx {
	struct canfd_frame frame;
	bool is_fd;	    /* read as CAN FD (CANFD_MTU bytes) */
	bool is_error;	    /* an error frame (CAN_ERR_FLAG): see linux/can/error.h */
	struct timespec ts; /* kernel receive time (CLOCK_REALTIME) */
	uint32_t new_drops; /* frames the kernel dropped since the last read */
};

/* Opens and binds a CAN_RAW socket on iface.  filters/n: the identifiers to
 * receive (n = 0: none but error frames); err_mask: CAN_ERR_* classes to
 * receive as error frames.  0 or a negative errno: -EAFNOSUPPORT when the
 * kernel has no CAN, -ENODEV when iface does not exist. */
int cansock_open(struct cansock *s, const char *iface, bool fd_mode,
		 const struct can_filter *filters, unsigned n, can_err_mask_t err_mask);
/* 1: one frame in *rx; 0: nothing to read; <0: errno (-ENETDOWN when the
 * interface went down). */
int cansock_recv(struct cansock *s, struct cansock_rx *rx);
/* 0, or a negative errno (-ENOBUFS when the transmit queue is full). */
int cansock_send(struct cansock *s, const struct canfd_frame *f, bool is_fd);
void cansock_close(struct cansock *s);

#endif
