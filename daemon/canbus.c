/* canbus.c — SocketCAN CAN_RAW helpers.  Kept deliberately thin: policy
 * (which IDs, what to do on errors) belongs to the callers. */
#include <errno.h>
#include <fcntl.h>
#include <net/if.h>
#include <poll.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include "daemon/canbus.h"

static int set_int_opt(int sock, int level, int name, int val)
{
	if (setsockopt(sock, level, name, &val, sizeof(val)) < 0)
		return -errno;
	return 0;
}

static int apply_flags(int s, unsigned flags)
{
	int rc = 0;
	/* CAN FD must be enabled before bind so that the kernel checks the MTU
	 * of the interface at the first FD send, not silently later. */
	if (flags & CANBUS_FD)
		rc = set_int_opt(s, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, 1);
	if (rc == 0 && (flags & CANBUS_TIMESTAMPS))
		rc = set_int_opt(s, SOL_SOCKET, SO_TIMESTAMPNS, 1);
	if (rc == 0 && (flags & CANBUS_NO_LOOPBACK))
		rc = set_int_opt(s, SOL_CAN_RAW, CAN_RAW_LOOPBACK, 0);
	if (rc == 0 && (flags & CANBUS_NONBLOCK)) {
		int fl = fcntl(s, F_GETFL);
		if (fl < 0 || fcntl(s, F_SETFL, fl | O_NONBLOCK) < 0)
			rc = -errno;
	}
	return rc;
}

int canbus_open(const char *ifname, unsigned flags)
{
	if (!ifname || !*ifname || strlen(ifname) >= IFNAMSIZ)
		return -EINVAL;
	int s = socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
	if (s < 0)
		return -errno;
	int rc = apply_flags(s, flags);
	if (rc == 0) {
		unsigned idx = if_nametoindex(ifname);
		struct sockaddr_can addr;
		memset(&addr, 0, sizeof(addr));
		addr.can_family = AF_CAN;
		addr.can_ifindex = (int)idx;
		if (idx == 0)
			rc = -ENODEV;
		else if (bind(s, (struct sockaddr *)&addr, sizeof(addr)) < 0)
			rc = -errno;
	}
	if (rc < 0) {
		close(s);
		return rc;
	}
	return s;
}

int canbus_set_filters(int sock, const struct can_filter *filters, size_t n)
{
	if (n && !filters)
		return -EINVAL;
	socklen_t len = (socklen_t)(n * sizeof(*filters));
	if (setsockopt(sock, SOL_CAN_RAW, CAN_RAW_FILTER, n ? filters : NULL, len) < 0)
		return -errno;
	return 0;
}

int canbus_set_err_filter(int sock, can_err_mask_t mask)
{
	if (setsockopt(sock, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &mask, sizeof(mask)) < 0)
		return -errno;
	return 0;
}

int canbus_set_rcvbuf(int sock, int bytes)
{
	int got = 0;
	socklen_t len = sizeof(got);
	/* FORCE needs CAP_NET_ADMIN; without it the plain option still gets
	 * what rmem_max allows, which the caller compares with what it asked. */
	int rc = set_int_opt(sock, SOL_SOCKET, SO_RCVBUFFORCE, bytes);
	if (rc != 0)
		rc = set_int_opt(sock, SOL_SOCKET, SO_RCVBUF, bytes);
	if (rc != 0)
		return rc;
	if (getsockopt(sock, SOL_SOCKET, SO_RCVBUF, &got, &len) != 0)
		return -errno;
	return got;
}

int canbus_send(int sock, const struct canfd_frame *frame, bool fd)
{
	size_t mtu = fd ? CANFD_MTU : CAN_MTU;
	if (!frame || (!fd && frame->len > CAN_MAX_DLEN) || frame->len > CANFD_MAX_DLEN)
		return -EINVAL;
	ssize_t w;
	do
		w = write(sock, frame, mtu);
	while (w < 0 && errno == EINTR);
	if (w < 0)
		return -errno;
	return (size_t)w == mtu ? 0 : -EIO;
}

static void take_timestamp(struct msghdr *msg, struct timespec *ts)
{
	for (struct cmsghdr *c = CMSG_FIRSTHDR(msg); c; c = CMSG_NXTHDR(msg, c))
		if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_TIMESTAMPNS) {
			memcpy(ts, CMSG_DATA(c), sizeof(*ts));
			return;
		}
	clock_gettime(CLOCK_REALTIME, ts);
}

int canbus_recv(int sock, struct canfd_frame *frame, bool *fd, struct timespec *ts, int timeout_ms)
{
	struct pollfd p = { .fd = sock, .events = POLLIN };
	int n;
	do
		n = poll(&p, 1, timeout_ms);
	while (n < 0 && errno == EINTR);
	if (n < 0)
		return -errno;
	if (n == 0)
		return 0;
	struct iovec iov = { .iov_base = frame, .iov_len = sizeof(*frame) };
	union { /* aligned for struct cmsghdr, as CMSG_FIRSTHDR expects */
		char buf[CMSG_SPACE(sizeof(struct timespec))];
		struct cmsghdr align;
	} ctrl;
	struct msghdr msg = { .msg_iov = &iov,
			      .msg_iovlen = 1,
			      .msg_control = ctrl.buf,
			      .msg_controllen = sizeof(ctrl.buf) };
	ssize_t r = recvmsg(sock, &msg, 0);
	if (r < 0)
		return errno == EAGAIN ? 0 : -errno;
	if (r != CAN_MTU && r != CANFD_MTU)
		return -EIO; /* not a whole frame: never hand out a partial one */
	if (fd)
		*fd = r == CANFD_MTU;
	if (ts)
		take_timestamp(&msg, ts);
	return 1;
}

void canbus_close(int sock)
{
	if (sock >= 0)
		close(sock);
}

const char *canbus_strerror(int err, const char *ifname, char *buf, size_t len)
{
	const char *i = ifname && *ifname ? ifname : "(none)";
	switch (-err) {
	case EAFNOSUPPORT:
	case EPROTONOSUPPORT:
		snprintf(buf, len,
			 "CAN interface %s: this kernel has no SocketCAN (AF_CAN) support; load it "
			 "with 'modprobe can-raw' or run inside the test VM (tests/vm/run -- CMD)",
			 i);
		break;
	case ENODEV:
		snprintf(buf, len,
			 "CAN interface %s does not exist; check -i, or create a virtual bus with "
			 "'ip link add dev %s type vcan && ip link set %s up'",
			 i, i, i);
		break;
	case ENETDOWN:
		snprintf(buf, len, "CAN interface %s is down; bring it up with 'ip link set %s up'",
			 i, i);
		break;
	case EINVAL:
		snprintf(
		    buf, len,
		    "CAN interface %s: invalid name or frame, or CAN FD on an interface without "
		    "CAN FD (set 'ip link set %s mtu 72')",
		    i, i);
		break;
	case ENOBUFS:
	case EAGAIN:
		snprintf(buf, len,
			 "CAN interface %s: transmit queue full (no other node acknowledging, or "
			 "bus-off?); check the bus and 'ip -details link show %s'",
			 i, i);
		break;
	default:
		snprintf(buf, len, "CAN interface %s: %s", i, strerror(-err));
		break;
	}
	return buf;
}
