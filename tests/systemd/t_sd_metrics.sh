# Metrics under the shipped unit (issue 17): node_exporter's own folder is
# read-only in the sandbox, so vibrod says so once; with textfile_dir in
# the unit's RuntimeDirectory and the drop-in metrics.conf.example, Debian's
# prometheus-node-exporter, run as an unprivileged user on its default
# folder, serves vibrod's series, and the link goes when the unit stops.
. tests/systemd/lib.sh
command -v prometheus-node-exporter >/dev/null || fail "prometheus-node-exporter missing (tests/deps.sh)"
ne=/var/lib/prometheus/node-exporter
mkdir -p /etc/vibrod "$ne"
dropin=/etc/systemd/system/vibrod@$IF.service.d
trap '_r=$?; rm -rf "$dropin"; systemctl daemon-reload; (exit $_r); sd_cleanup' EXIT
# shellcheck disable=SC2086
start_plant $CALM_PLANT
# 1. The folder node_exporter reads, straight: refused by the sandbox.
{ calm_conf; printf '[metrics]\ntextfile_dir = %s\n' "$ne"; } >/etc/vibrod/$IF.conf
sd_start "$UNIT"
wait_journal "$UNIT" "metrics: cannot write $ne" 20 || fail "no log line about the read-only $ne"
sleep 2
n=$(journal "$UNIT" | grep -c 'metrics: cannot write')
[ "$n" -eq 1 ] || fail "'metrics: cannot write' logged $n times, want once"
journal "$UNIT" | grep 'metrics: cannot write'
[ -e "$ne/vibrod_$IF.prom" ] && fail "$ne/vibrod_$IF.prom exists though the sandbox forbids it"
# 2. The unit's RuntimeDirectory and the drop-in.
{ calm_conf; printf '[metrics]\ntextfile_dir = /run/vibrod/%s\n' "$IF"; } >/etc/vibrod/$IF.conf
mkdir -p "$dropin"
cp /usr/share/doc/vibrod/metrics.conf.example "$dropin/metrics.conf"
systemctl daemon-reload
timeout 90 systemctl restart "$UNIT" || fail "restart with the drop-in failed"
_end=$(($(date +%s) + 20))
until [ -s "$ne/vibrod_$IF.prom" ]; do
	[ "$(date +%s)" -le "$_end" ] || fail "no $ne/vibrod_$IF.prom: $(ls -la "$ne" /run/vibrod/$IF 2>&1)"
	sleep 0.3
done
ls -la "$ne" "/run/vibrod/$IF"
ip link set lo up 2>/dev/null
port=$((19100 + $$ % 800))
setpriv --reuid=nobody --regid=nogroup --clear-groups prometheus-node-exporter \
	--web.listen-address="127.0.0.1:$port" --collector.disable-defaults --collector.textfile \
	>"$T/exporter.log" 2>&1 &
PIDS="$PIDS $!"
_end=$(($(date +%s) + 30))
until /usr/bin/python3 -c 'import sys, urllib.request
print(urllib.request.urlopen(sys.argv[1], timeout=5).read().decode())' \
	"http://127.0.0.1:$port/metrics" >"$T/metrics.txt" 2>"$T/fetch.err" &&
	grep -q "^vibrod_mode{iface=\"$IF\"} 0" "$T/metrics.txt"; do
	[ "$(date +%s)" -le "$_end" ] || fail "node_exporter does not serve vibrod_mode: $(cat "$T/fetch.err"; grep -i 'textfile\|vibrod_mode' "$T/metrics.txt"; tail -n 5 "$T/exporter.log")"
	sleep 0.5
done
grep -q '^node_textfile_scrape_error 0' "$T/metrics.txt" ||
	fail "node_exporter's textfile collector failed: $(grep textfile "$T/metrics.txt")"
grep "^vibrod_mode{\|^vibrod_last_update_seconds{" "$T/metrics.txt"
systemctl stop "$UNIT"
[ -e "$ne/vibrod_$IF.prom" ] || [ -L "$ne/vibrod_$IF.prom" ] && fail "the link stayed after the unit stopped"
echo "ok: refused with one log line; served through the drop-in's link, gone at stop"
