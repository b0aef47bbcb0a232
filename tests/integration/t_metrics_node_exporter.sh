# Metrics for a fleet: vibrod writes its Prometheus textfile, Debian's
# prometheus-node-exporter serves it with its textfile collector on
# 127.0.0.1, and an independent parser (python3-prometheus-client) checks
# names, units, labels and values against vibrod's status frames
# (tests/integration/metrics_check.py).
. tests/integration/lib.sh
command -v prometheus-node-exporter >/dev/null || fail "prometheus-node-exporter missing (tests/deps.sh)"
ip link set lo up 2>/dev/null
mkdir -p "$T/prom"
# Heartbeat timeouts of 5 s: a starved VM delays the plant's heartbeats.
printf '[metrics]\ntextfile_dir = %s\n[nodes]\nreg1_timeout_ms = 5000\nreg2_timeout_ms = 5000\nadc_timeout_ms = 5000\n' \
	"$T/prom" >"$T/m.conf"
port=$((19100 + $$ % 800))
prometheus-node-exporter --web.listen-address="127.0.0.1:$port" --collector.disable-defaults \
	--collector.textfile --collector.textfile.directory="$T/prom" >"$T/exporter.log" 2>&1 &
PIDS="$PIDS $!"
start_plant
start_daemon -c "$T/m.conf"
wait_for "$T/vibrod.err" 'ready' 30 || fail "vibrod not ready"
"$B/vibroctl" -i "$IF" --timeout 10 mode air_cushion >"$T/ctl.log" 2>&1 || fail "mode air_cushion refused: $(cat "$T/ctl.log")"
wait_for "$T/vibrod.err" 'AIR_CUSHION confirmed' 120 || fail "air cushion not confirmed"
sleep 2
[ -e "$T/prom/vibrod_$IF.prom" ] || fail "no $T/prom/vibrod_$IF.prom"
ls -a "$T/prom" | grep -q '\.tmp$' && sleep 0.5
"$B/vibroctl" -i "$IF" --timeout 10 status --json >"$T/status.json" 2>&1 || fail "vibroctl status failed"
/usr/bin/python3 tests/integration/metrics_check.py "http://127.0.0.1:$port/metrics" "$IF" \
	"$T/status.json" >"$T/check.log" 2>&1
rc=$?
cat "$T/check.log"
[ $rc -eq 0 ] || fail "metrics check failed"
exit 0
