#!/bin/sh
# t_systemd_security.sh — the installed vibrod@.service and vibrod.service
# score an overall exposure of at most 1.0 ("SAFE") in
# `systemd-analyze security --offline=yes`, and systemd parses them without
# a complaint about the units themselves.  The figure is in README.md; each
# setting still counted is explained in docs/vibrod.md ("systemd").
# Reproduce: make install DESTDIR=/tmp/s PREFIX=/usr &&
#   systemd-analyze security --offline=yes /tmp/s/lib/systemd/system/vibrod@.service
set -u
B=${B:-build}
name=t_systemd_security
MAX=${VIBRO_EXPOSURE_MAX:-1.0}
command -v systemd-analyze >/dev/null || { echo "$name: systemd-analyze is missing (apt-get install systemd)"; exit 1; }
stage=$(mktemp -d) || exit 1
trap 'rm -rf "$stage"' EXIT
make --no-print-directory -s B="$B" install DESTDIR="$stage" PREFIX=/usr >"$stage.log" 2>&1 ||
	{ echo "$name: make install failed:"; tail -n 20 "$stage.log"; rm -f "$stage.log"; exit 1; }
rm -f "$stage.log"
unitdir=$stage$(pkg-config --variable=systemdsystemunitdir systemd 2>/dev/null || echo /lib/systemd/system)
rc=0
for u in vibrod@.service vibrod.service; do
	f=$unitdir/$u
	[ -s "$f" ] || { echo "$name: $u was not installed in $unitdir"; rc=1; continue; }
	out=$(systemd-analyze security --offline=yes --no-pager "$f" 2>&1)
	score=$(echo "$out" | sed -n 's/.*Overall exposure level for [^:]*: \([0-9.]*\) .*/\1/p')
	if [ -z "$score" ]; then
		echo "$name: no overall exposure for $u:"
		echo "$out" | tail -n 20
		rc=1
		continue
	fi
	echo "$name: $u overall exposure $score (at most $MAX)"
	# What still counts, for docs/vibrod.md.
	echo "$out" | grep -E '^ *✗' | sed 's/^/    /'
	if ! awk -v s="$score" -v m="$MAX" 'BEGIN { exit !(s <= m) }'; then
		echo "$name: $u scores $score, above $MAX; see the ✗ lines above"
		rc=1
	fi
	# A unit systemd cannot parse would score, but not start.  verify
	# looks for the device and vibrod on this host: those are not the unit's fault.
	inst=$u
	[ "$u" = vibrod@.service ] && inst=vibrod@vcan0.service
	v=$(systemd-analyze verify --man=no "$unitdir/$inst" 2>&1 |
		grep -v 'sys-subsystem-net-devices\|/usr/sbin/vibrod' || true)
	if [ -n "$v" ]; then
		echo "$name: systemd-analyze verify complains about $u:"
		echo "$v"
		rc=1
	fi
done
exit "$rc"
