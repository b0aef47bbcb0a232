/* canif.h — the CAN interface as a device (not as a socket), through
 * libsocketcan's netlink calls: its controller state, a bus-off restart, and
 * the bitrate at start.  Virtual interfaces (vcan) have no controller: the
 * calls then report -EOPNOTSUPP and the daemon relies on error frames.
 *
 * Setting the bitrate needs CAP_NET_ADMIN and the interface down.  On a
 * systemd host it is usually better done outside the daemon, either with
 *   ExecStartPre=+/sbin/ip link set can0 down type can bitrate 500000 restart-ms 100
 *   ExecStartPre=+/sbin/ip link set can0 up
 * in the unit (the "+" runs it with full privileges), or with systemd-networkd:
 *   [Match] Name=can0   [CAN] BitRate=500K RestartSec=100ms
 * (see docs and vibrod.conf(5)); then leave [can] bitrate = 0.
 */
#ifndef VIBRO_CANIF_H
#define VIBRO_CANIF_H

#include <stdbool.h>
#include <stdint.h>

enum canif_state {
	CANIF_ACTIVE = 0,
	CANIF_WARNING,
	CANIF_PASSIVE,
	CANIF_BUS_OFF,
	CANIF_STOPPED,
	CANIF_SLEEPING,
	CANIF_UNKNOWN, /* no controller (vcan) or no answer */
};

/* True when iface is backed by a device (not vcan/vxcan) that reports a
 * controller state.  Asked without libsocketcan first, because libsocketcan
 * prints to stderr about interfaces that have no CAN link data. */
bool canif_has_controller(const char *iface);
/* Controller state of iface; CANIF_UNKNOWN when it has none. */
enum canif_state canif_state(const char *iface);
const char *canif_state_name(enum canif_state st);
/* Restart after bus-off: 0 or a negative errno. */
int canif_restart(const char *iface);
/* Sets bitrate (and restart_ms when > 0) with the interface stopped, then
 * starts it.  0 or a negative errno (-EPERM without CAP_NET_ADMIN,
 * -EOPNOTSUPP on an interface without bit timing, such as vcan). */
int canif_configure(const char *iface, uint32_t bitrate, uint32_t restart_ms);

#endif
