#!/bin/sh
# tools/deps.sh — make sure every Debian package the build, the tests and the
# demo need is installed.  `make check` and `make demo` call this first.
#
# Contract: exits 0 when everything is present (fast: one dpkg-query call).
# As root it installs what is missing (one `apt-get update`, then one
# `apt-get install`).  As another user it prints the exact install line and
# exits 1, so nothing half-works.
#
# One list, grouped by what needs it; later features add their packages here.
set -eu

PKGS="
pkg-config make gcc clang-format
libsocketcan-dev libsystemd-dev libinih-dev libcmocka-dev
can-utils iproute2 cpio kmod
qemu-system-x86 linux-image-amd64 busybox-static
gnuplot-nox python3
python3-canmatrix
clang libclang-rt-14-dev gcovr valgrind
prometheus-node-exporter python3-prometheus-client
"

missing=""
for p in $PKGS; do
	st=$(dpkg-query -W -f='${db:Status-Abbrev}' "$p" 2>/dev/null || true)
	case "$st" in
	ii*) ;;
	*) missing="$missing $p" ;;
	esac
done

[ -z "$missing" ] && exit 0

echo "deps: missing Debian packages:$missing" >&2
if [ "$(id -u)" -ne 0 ]; then
	echo "deps: run as root, or install them yourself:" >&2
	echo "  sudo apt-get update && sudo apt-get install -y$missing" >&2
	exit 1
fi

export DEBIAN_FRONTEND=noninteractive
echo "deps: apt-get update (progress below)..." >&2
apt-get update -q >&2
echo "deps: installing$missing (a cold install takes a few minutes)..." >&2
# shellcheck disable=SC2086
apt-get install -y -q --no-install-recommends $missing >&2
echo "deps: done" >&2
