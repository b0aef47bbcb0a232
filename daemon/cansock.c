/* cansock.c — the daemon's CAN_RAW socket (see cansock.h). */
#include "daemon/cansock.h"

#include "daemon/canbus.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>
#include <linux/can/raw.h>

/* The socket itself comes from canbus_open(); what the daemon adds is its
 * filter set, the error classes, and the drop counter. */
int cansock_open(struct cansock *s, const char *iface, bool fd_mode,
		 const struct can_filter *filters, unsigned n, can_err_mask_t err_mask)
{
	const int on = 1;
	memset(s, 0, sizeof(*s));
	s->fd = -1;
	if (strlen(iface) >= sizeof(s->iface) || n > CANSOCK_MAX_FILTERS)
		return -EINVAL;
	snprintf(s->iface, sizeof(s->iface), "%s", iface);
	s->fd_mode = fd_mode;
	int fd =
	    canbus_open(iface, CANBUS_NONBLOCK | CANBUS_TIMESTAMPS | (fd_mode ? CANBUS_FD : 0));
	if (fd < 0)
		return fd;
	s->fd = fd;
	int rc = canbus_set_filters(fd, filters, n);
	if (rc == 0)
		rc = canbus_set_err_filter(fd, err_mask);
	if (rc == 0 && setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof(on)) != 0)
		rc = -errno;
	if (rc < 0)
		cansock_close(s);
	return rc < 0 ? rc : 0;
}

static void read_cmsgs(struct cansock *s, struct msghdr *msg, struct cansock_rx *rx)
{
	for (struct cmsghdr *c = CMSG_FIRSTHDR(msg); c; c = CMSG_NXTHDR(msg, c)) {
		if (c->cmsg_level != SOL_SOCKET)
			continue;
		if (c->cmsg_type == SO_TIMESTAMPNS) {
			memcpy(&rx->ts, CMSG_DATA(c), sizeof(rx->ts));
		} else if (c->cmsg_type == SO_RXQ_OVFL) {
			uint32_t d;
			memcpy(&d, CMSG_DATA(c), sizeof(d));
			rx->new_drops = d - s->drops; /* the counter wraps: unsigned math */
			s->drops = d;
		}
	}
}

int cansock_recv(struct cansock *s, struct cansock_rx *rx)
{
	/* Room for exactly what configure() enables: one timestamp, one counter. */
	union {
		char buf[CMSG_SPACE(sizeof(struct timespec)) + CMSG_SPACE(sizeof(uint32_t))];
		struct cmsghdr align;
	} ctl;
	struct iovec iov = { .iov_base = &rx->frame, .iov_len = sizeof(rx->frame) };
	struct msghdr msg = { .msg_iov = &iov,
			      .msg_iovlen = 1,
			      .msg_control = ctl.buf,
			      .msg_controllen = sizeof(ctl.buf) };
	memset(rx, 0, sizeof(*rx));
	ssize_t n = recvmsg(s->fd, &msg, MSG_DONTWAIT);
	if (n < 0)
		return errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR ? 0 : -errno;
	if (n != CAN_MTU && n != CANFD_MTU)
		return -EPROTO;
	rx->is_fd = n == CANFD_MTU;
	rx->is_error = (rx->frame.can_id & CAN_ERR_FLAG) != 0;
	if (msg.msg_flags & MSG_CTRUNC)
		return -EMSGSIZE; /* a control buffer too small is a bug, say so */
	read_cmsgs(s, &msg, rx);
	return 1;
}

int cansock_send(struct cansock *s, const struct canfd_frame *f, bool is_fd)
{
	int rc = canbus_send(s->fd, f, is_fd);
	return rc < 0 ? rc : 0;
}

void cansock_close(struct cansock *s)
{
	canbus_close(s->fd);
	s->fd = -1;
}
