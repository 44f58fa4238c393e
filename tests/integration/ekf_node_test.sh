#!/usr/bin/env bash
# Launch-free integration test of actuator_ekf: sim_node and ekf_node as processes; an inner
# leakage injected at run time is estimated; the node keeps up; SIGINT exits cleanly.
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
json() { python3 -c "import json,sys; d=json.load(open('$1')); sys.exit(0 if ($2) else 1)"; }

start ekf "$RUN" actuator_ekf ekf_node
check "ekf_node is up" wait_log ekf "running filters" 30
start sim "$RUN" actuator_sim sim_node --ros-args -p wait_for_subscribers:=1 -p profile:=pilot \
  -p profile_amplitude:=0.01
check "estimates are published" probe wait /ekf/cyl1/estimates --timeout 30
check "healthy coil resistance near 10 ohm" probe until /ekf/ddv/estimates \
  --expr "abs(coil_resistance_1 - 10.0) < 0.2 and resets == 0" --window 10 --timeout 20
# Rates in sample time: one estimate every 20 samples, none missed or reordered. The arrival
# rate (wall clock) is logged, not checked: a fresh-clone CI run (2026-12-23, unit tests and the
# evaluation suite beside this test on 2 cores) failed "40 <= arrivals/s <= 60" over a 2 s
# window while the stamps were right; how fast the graph keeps up is graph_benchmark's figure.
probe rate /ekf/ddv/estimates --seconds 3 > "$IT_TMP/rate.json"
log "rate: $(cut -c1-160 "$IT_TMP/rate.json")"
check "estimates every 20 samples (50 Hz in sample time), stamps strictly increasing" json "$IT_TMP/rate.json" \
  "d['count'] >= 10 and d['stamp_steps_ns'] == [20000000] and d['reordered'] == 0"

# inject a x10 inner leakage on system 1 at run time
check "inject inner leakage x10" "$RUN" actuator_sim sim_param set /sim_node fault.inner_leakage.system1 10.0
t0=$(date +%s.%N)
check "leakage estimate within 20 % of the injected 1e-12 (within 20 s)" probe until /ekf/cyl1/estimates \
  --expr "abs(inner_leakage / 1e-12 - 1) < 0.2" --window 25 --timeout 20
t1=$(date +%s.%N)
log "leakage estimate within 20 % after $(python3 -c "print(f'{$t1 - $t0:.1f}')") s (wall clock, incl. probe start)"
check "system 2 leakage stays healthy" probe until /ekf/cyl2/estimates \
  --expr "inner_leakage < 4e-13" --window 10 --timeout 5

# keeping up with 1 kHz: every sample is filtered (checked at the end, from both nodes' counts)
# and the estimates stay contiguous in sample time while the leakage is estimated; the ratio of
# sample time to wall time is logged for the reader
probe rate /ekf/ddv/estimates --seconds 2 > "$IT_TMP/rate2.json"
log "estimates after the injection: $(python3 -c "import json; d=json.load(open('$IT_TMP/rate2.json')); print(f\"{d['count']} frames, sample time / wall time {d['stamp_rate_hz'] and d['rate_hz'] / d['stamp_rate_hz']:.2f}\")")"
check "estimates contiguous after the injection (every 20 samples, none reordered)" json "$IT_TMP/rate2.json" \
  "d['count'] >= 10 and d['stamp_steps_ns'] == [20000000] and d['reordered'] == 0"

# the reset service restarts the filters, and they come back
call_reset() {
  python3 - <<'PY'
import sys, rclpy
from std_srvs.srv import Trigger
rclpy.init()
n = rclpy.create_node("reset_client")
c = n.create_client(Trigger, "/ekf_node/reset")
if not c.wait_for_service(timeout_sec=10.0):
    sys.exit("reset service not available")
f = c.call_async(Trigger.Request())
rclpy.spin_until_future_complete(n, f, timeout_sec=10.0)
r = f.result()
print(r.message)
sys.exit(0 if r is not None and r.success else 1)
PY
}
check "~/reset answers success" call_reset
check "filters restarted (resets counted) and estimating again" probe until /ekf/ddv/estimates \
  --expr "resets >= 1 and abs(coil_resistance_1 - 10.0) < 0.5" --window 5 --timeout 20
check "ekf_node logs the restart with its reason" wait_log ekf \
  "filters restarted at [0-9.]+ s: ddv \(restart 1 of this run\): reset requested through ~/reset" 10

stop sim INT; check "sim exits 0 on SIGINT (code $IT_RC)" test "$IT_RC" -eq 0
stop ekf INT; check "ekf_node exits 0 on SIGINT (code $IT_RC)" test "$IT_RC" -eq 0
published=$(grep -Eo 'after [0-9]+ samples' "$IT_TMP/sim.log" | grep -Eo '[0-9]+')
processed=$(grep -Eo 'stopped after [0-9]+ samples' "$IT_TMP/ekf.log" | grep -Eo '[0-9]+')
log "sim published ${published:-?}, ekf processed ${processed:-?}"
check "ekf_node processed every published sample" test "${processed:-0}" -eq "${published:-1}"

"$RUN" actuator_ekf ekf_node --ros-args -p cylinder.t_para:=-1.0 > "$IT_TMP/bad.txt" 2>&1
rc=$?
check "bad tuning refused at start (exit 2, with the range)" test "$rc" -eq 2 -a -n "$(grep 'cylinder.t_para' "$IT_TMP/bad.txt")"
left=$(pgrep -f "$IT_TMP" || true)
check "no leftover processes" test -z "$left"
summary
