/* canbus.h — thin SocketCAN (CAN_RAW) helpers shared by vibroctl, vibrod and
 * vibro-plant.  Every function returns >= 0 on success or a negative errno;
 * canbus_strerror() turns that into one line that names the interface and
 * says what to do. */
#ifndef VIBRO_CANBUS_H
#define VIBRO_CANBUS_H

#include <stdbool.h>
#include <stddef.h>
#include <time.h>
#include <linux/can.h>
#include <linux/can/raw.h>

#define CANBUS_FD	   0x1u /* also send/receive CAN FD frames (interface MTU 72) */
#define CANBUS_NONBLOCK	   0x2u /* O_NONBLOCK socket (for an event loop) */
#define CANBUS_TIMESTAMPS  0x4u /* kernel receive timestamps (SO_TIMESTAMPNS) */
#define CANBUS_NO_LOOPBACK 0x8u /* do not see frames other sockets on this host sent */

/* Open a CAN_RAW socket bound to ifname.  Returns the socket or -errno. */
int canbus_open(const char *ifname, unsigned flags);
/* Receive only frames matching the filters (n = 0: receive nothing). */
int canbus_set_filters(int sock, const struct can_filter *filters, size_t n);
/* Error frames to deliver (CAN_ERR_* mask, 0 = none). */
int canbus_set_err_filter(int sock, can_err_mask_t mask);
/* Receive buffer of at least bytes (SO_RCVBUFFORCE when allowed, else
 * SO_RCVBUF, which net.core.rmem_max caps).  Returns the size the kernel
 * granted (its accounting, about twice what it stores) or -errno. */
int canbus_set_rcvbuf(int sock, int bytes);
/* Send one frame; fd selects CANFD_MTU instead of CAN_MTU. */
int canbus_send(int sock, const struct canfd_frame *frame, bool fd);
/* Wait up to timeout_ms (-1 = forever, 0 = poll) for one frame.  Returns 1
 * with *frame, *fd (read as CAN FD) and *ts (kernel timestamp if enabled,
 * else CLOCK_REALTIME at receipt; may be NULL) filled, 0 on timeout, or -errno. */
int canbus_recv(int sock, struct canfd_frame *frame, bool *fd, struct timespec *ts, int timeout_ms);
/* Close (ignores -1). */
void canbus_close(int sock);
/* One line explaining err for ifname, with the remedy; returns buf. */
const char *canbus_strerror(int err, const char *ifname, char *buf, size_t len);

#endif
