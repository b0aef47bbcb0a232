#!/bin/sh
# t_install.sh — `make install` into a staged tree puts every program, both
# units, the tmpfiles.d entry, the examples and the four man pages where
# they belong, writes nothing under /etc, and `make uninstall` leaves the
# staged tree empty.  The man pages are valid roff, and each program's page lists
# every option its --help does (docs/man-from-help.sh makes them from it).
set -u
B=${B:-build}
name=t_install
stage=$(mktemp -d) || exit 1
trap 'rm -rf "$stage" "$stage.log"' EXIT
rc=0
mk() { make --no-print-directory -s B="$B" PREFIX=/usr DESTDIR="$stage" "$@" >"$stage.log" 2>&1 ||
	{ echo "$name: make $* failed:"; tail -n 20 "$stage.log"; exit 1; }; }
mk install
unitdir=$(pkg-config --variable=systemdsystemunitdir systemd 2>/dev/null || echo /lib/systemd/system)
tmpfilesdir=$(pkg-config --variable=tmpfilesdir systemd 2>/dev/null || echo /usr/lib/tmpfiles.d)
for f in /usr/sbin/vibrod /usr/bin/vibroctl /usr/bin/vibro-plant \
	"$unitdir/vibrod@.service" "$unitdir/vibrod.service" "$tmpfilesdir/vibrod.conf" \
	/usr/share/doc/vibrod/vibrod.conf.example /usr/share/doc/vibrod/realtime.conf.example \
	/usr/share/doc/vibrod/metrics.conf.example \
	/usr/share/doc/vibrod/80-vibrod-can.network.example \
	/usr/share/man/man8/vibrod.8 /usr/share/man/man1/vibroctl.1 \
	/usr/share/man/man1/vibro-plant.1 /usr/share/man/man5/vibrod.conf.5; do
	[ -s "$stage$f" ] || { echo "$name: $f not installed"; rc=1; }
done
for p in usr/sbin/vibrod usr/bin/vibroctl usr/bin/vibro-plant; do
	[ -x "$stage/$p" ] || { echo "$name: /$p is not executable"; rc=1; }
done
grep -q "^ExecStart=.*/usr/sbin/vibrod -i %i" "$stage$unitdir/vibrod@.service" ||
	{ echo "$name: vibrod@.service does not start /usr/sbin/vibrod -i %i"; rc=1; }
if [ -e "$stage/etc" ]; then
	echo "$name: install wrote under /etc (it must never touch /etc/vibrod):"
	find "$stage/etc"
	rc=1
fi

# Man pages: no groff warnings, and every long option of --help is in them.
for m in man8/vibrod.8 man1/vibroctl.1 man1/vibro-plant.1 man5/vibrod.conf.5; do
	w=$(groff -man -Tutf8 -ww -z "$stage/usr/share/man/$m" 2>&1)
	[ -z "$w" ] || { echo "$name: groff warns about $m:"; echo "$w"; rc=1; }
done
for p in vibrod vibroctl vibro-plant; do
	m=$(ls "$stage"/usr/share/man/man*/"$p".[18] 2>/dev/null)
	text=$(MANWIDTH=200 man -l "$m" 2>/dev/null)
	for o in $("$B/$p" --help | grep -o -- '--[a-z][a-z-]*' | sort -u); do
		echo "$text" | grep -q -- "$o" || { echo "$name: $m lacks $o of '$p --help'"; rc=1; }
	done
done

mk uninstall
left=$(find "$stage" -mindepth 1)
if [ -n "$left" ]; then
	echo "$name: the staged tree is not empty after make uninstall:"
	echo "$left"
	rc=1
fi
[ "$rc" -eq 0 ] && echo "$name: install, man pages and uninstall: ok"
exit "$rc"
