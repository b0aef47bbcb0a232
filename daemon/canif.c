/* canif.c — CAN controller state, restart and bitrate via libsocketcan. */
#include "daemon/canif.h"

#include <errno.h>
#include <stdio.h>
#include <unistd.h>
#include <libsocketcan.h>
#include <linux/can/netlink.h>

/* libsocketcan returns -1 with errno left as the netlink layer set it, or
 * not set at all: turn that into one negative errno. */
static int err_of(void)
{
	return errno > 0 ? -errno : -EIO;
}

enum canif_state canif_state(const char *iface)
{
	int st = 0;
	errno = 0;
	if (can_get_state(iface, &st) != 0)
		return CANIF_UNKNOWN;
	switch (st) {
	case CAN_STATE_ERROR_ACTIVE:
		return CANIF_ACTIVE;
	case CAN_STATE_ERROR_WARNING:
		return CANIF_WARNING;
	case CAN_STATE_ERROR_PASSIVE:
		return CANIF_PASSIVE;
	case CAN_STATE_BUS_OFF:
		return CANIF_BUS_OFF;
	case CAN_STATE_STOPPED:
		return CANIF_STOPPED;
	case CAN_STATE_SLEEPING:
		return CANIF_SLEEPING;
	default:
		return CANIF_UNKNOWN;
	}
}

bool canif_has_controller(const char *iface)
{
	char path[80];
	snprintf(path, sizeof(path), "/sys/class/net/%s/device", iface);
	return access(path, F_OK) == 0 && canif_state(iface) != CANIF_UNKNOWN;
}

const char *canif_state_name(enum canif_state st)
{
	static const char *const names[] = { "error-active", "error-warning", "error-passive",
					     "bus-off",	     "stopped",	      "sleeping",
					     "unknown" };
	return (unsigned)st <= CANIF_UNKNOWN ? names[st] : "?";
}

int canif_restart(const char *iface)
{
	errno = 0;
	return can_do_restart(iface) == 0 ? 0 : err_of();
}

int canif_configure(const char *iface, uint32_t bitrate, uint32_t restart_ms)
{
	int rc = 0;
	errno = 0;
	if (!canif_has_controller(iface))
		return -EOPNOTSUPP;
	if (can_do_stop(iface) != 0)
		return err_of();
	if (bitrate && can_set_bitrate(iface, bitrate) != 0)
		rc = err_of();
	if (rc == 0 && restart_ms && can_set_restart_ms(iface, restart_ms) != 0)
		rc = err_of();
	/* Start again even after a failure: never leave the bus down. */
	if (can_do_start(iface) != 0 && rc == 0)
		rc = err_of();
	return rc;
}
