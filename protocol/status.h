/* status.h — the one error convention of vibrod.
 *
 * A function that can fail returns an int: 0 for success (a few return a
 * positive remark, e.g. PROTO_CLAMPED, PROTO_SKIP), a negative value for a
 * failure.  A negative value is one of:
 *
 *   -errno           where errno says it (-EINVAL, -EBUSY, -ENOENT, ...);
 *   a module's code  from the module's own range below, for what errno
 *                    cannot say (a frame of a node we do not know, a config
 *                    key given twice).
 *
 * The ranges are disjoint from each other and from errno (whose values stay
 * below 4096), so a status says where it came from, a table of counters can
 * be indexed by it, and no module's code can be mistaken for another's.
 * Each module names its codes BASE - 1, BASE - 2, ... down to its _MAX, and
 * has a strerror of its own (proto_strerror, config_strerror).  Only main()
 * turns a status into an exit code (sysexits.h). */
#ifndef VIBRO_STATUS_H
#define VIBRO_STATUS_H

#define VIBRO_E_PROTO_BASE  (-10000) /* protocol/: PROTO_E_* */
#define VIBRO_E_CONFIG_BASE (-20000) /* config/: CONFIG_E_* */

#endif
