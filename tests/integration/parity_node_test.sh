#!/usr/bin/env bash
# Launch-free integration test of actuator_parity: sim_node and parity_node as processes. A
# healthy minute raises no alarm; the residual frame comes every sample, the statistics frame
# every 20th; a spool position sensor fault (lane 1, +50 um) raises the
# alarms of the residuals that see y_x (U independent and y_i independent) within 50 ms and not
# the y_x independent one; a model from /fdi/parity_model is re-designed, a bad one refused;
# SIGINT exits cleanly and every published sample was processed.
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
json() { python3 -c "import json,sys; d=json.load(open('$1')); sys.exit(0 if ($2) else 1)"; }
ONSET=61.0
cat > "$IT_TMP/scenario.yaml" <<YAML
name: parity_it
duration: 63.0
seed: 77
profile: {type: pilot, amplitude: 0.01, bandwidth: 2.0, mean_interval: 0.6}
faults:
  - {kind: spool_sensor, lane: 1, magnitude: 5.0e-5, onset: $ONSET}
YAML

# redesign_threshold 0: every model is re-designed (the default corrects the coil voltages for
# changes below 5 % and re-designs beyond): the re-design path runs with the true R
start parity "$RUN" actuator_parity parity_node --ros-args -p redesign_threshold:=0.0
check "parity_node is up" wait_log parity "families primary, secondary, nonlinear, set_of_models" 60
start watch python3 "$IT_DIR/parity_watch.py" --onset "$ONSET" --until 62.5 --timeout 150
check "the watcher sees parity_node's residuals before the simulator starts" wait_log watch "^matched" 60
# at twice real time (a minute of sample time in 30 s of the test command's 10 minutes): the
# checks are in sample time, and sim_node plus parity_node take some 0.4 core at 2 kHz
start sim "$RUN" actuator_sim sim_node --ros-args -p scenario:="$IT_TMP/scenario.yaml" -p publish_clock:=true \
  -p wait_for_subscribers:=1 -p real_time_factor:=2.0
check "residuals are published" probe wait /parity/residuals --timeout 30
# the two frames (actuator_parity.frames): per sample the alarm flags, levels and lane fits only;
# every 20th sample (statistics_every) the whole sample with the raw residuals and statistics
probe rate /parity/residuals --seconds 1 > "$IT_TMP/res_rate.json"
probe rate /parity/statistics --seconds 1 > "$IT_TMP/stat_rate.json"
check "residual frame: every sample, alarm flags without the statistics" json "$IT_TMP/res_rate.json" \
  "d['stamp_steps_ns'][0] == 1000000 and 'nonlinear.u_independent.alarm_mean' in d['names'] and not any(n.endswith(('.mean', '.var')) for n in d['names'])"
check "statistics frame: every 20th sample, raw residual, mean and variance" json "$IT_TMP/stat_rate.json" \
  "d['stamp_steps_ns'][0] == 20000000 and {'nonlinear.u_independent', 'nonlinear.u_independent.mean', 'nonlinear.u_independent.var'} <= set(d['names'])"

# re-design from /fdi/parity_model while the residuals run; then a model outside the ranges
publish_model() {  # publish_model NAME VALUE: one latched frame on /fdi/parity_model
  python3 - "$1" "$2" <<'PY'
import sys, time, rclpy
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
rclpy.init()
n = rclpy.create_node("model_pub")
q = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
pub = n.create_publisher(JointState, "/fdi/parity_model", q)
pub.publish(JointState(name=[sys.argv[1]], position=[float(sys.argv[2])]))
t_end = time.monotonic() + 10.0
while pub.get_subscription_count() == 0 and time.monotonic() < t_end:
    time.sleep(0.05)
time.sleep(1.0)  # let the reliable sample be delivered before the publisher goes away
PY
}
check "publish a parity model (R_C1 = 10 ohm, the true value)" publish_model ddv.coil_resistance_1 10.0
check "the model corrects the coil voltages" wait_log parity "first parity model: coil voltages corrected" 30
check "re-designed from /fdi/parity_model" wait_log parity "re-designed in" 30
check "publish an out-of-range model" publish_model ddv.coil_resistance_1 -3.0
check "out-of-range model refused with the reason" wait_log parity "parity model refused: .*coil_resistance_1" 20

wait "${IT_PIDS[watch]}"; rc=$?
unset 'IT_PIDS[watch]'
tail -1 "$IT_TMP/watch.log" > "$IT_TMP/watch.json"
log "watch: $(cat "$IT_TMP/watch.json")"
check "residuals watched through the fault (sim time $ONSET -> 62.5 s)" test "$rc" -eq 0
check "the watcher saw the healthy minute, every frame (${ONSET%.*} s at 1 kHz)" json "$IT_TMP/watch.json" \
  "d['frames'] > 60000 and d['missed'] == 0 and d['first_stamp'] < 0.01"
check "no alarm in the healthy minute (redesign included)" json "$IT_TMP/watch.json" "d['false_alarms'] == {}"
check "spool sensor fault: y_i-independent residual alarms within 50 ms" json "$IT_TMP/watch.json" \
  "d['delay_ms'].get('nonlinear.yi_independent', 1e9) <= 50 and d['delay_ms'].get('primary.yi_independent', 1e9) <= 50"
check "spool sensor fault: U-independent residual alarms within 50 ms" json "$IT_TMP/watch.json" \
  "d['delay_ms'].get('nonlinear.u_independent', 1e9) <= 50"
check "spool sensor fault: the y_x-independent residual stays silent for 200 ms" json "$IT_TMP/watch.json" \
  "d['delay_ms'].get('nonlinear.yx_independent', 1e9) > 200 and d['delay_ms'].get('primary.yx_independent', 1e9) > 200"

stop sim INT; check "sim exits 0 on SIGINT (code $IT_RC)" test "$IT_RC" -eq 0
stop parity INT; check "parity_node exits 0 on SIGINT (code $IT_RC)" test "$IT_RC" -eq 0
published=$(grep -Eo 'after [0-9]+ samples' "$IT_TMP/sim.log" | grep -Eo '[0-9]+' | tail -1)
processed=$(grep -Eo 'stopped after [0-9]+ residual samples' "$IT_TMP/parity.log" | grep -Eo '[0-9]+')
log "sim published ${published:-?}, parity produced residuals for ${processed:-?} (window: first 4 samples give none)"
check "parity_node processed every published sample" test "${processed:-0}" -eq "$(( ${published:-5} - 4 ))"

"$RUN" actuator_parity parity_node --ros-args -p threshold_scale:=1000.0 > "$IT_TMP/bad.txt" 2>&1
rc=$?
check "bad parameter refused at start (exit 2, with the range)" test "$rc" -eq 2 -a -n "$(grep 'threshold_scale' "$IT_TMP/bad.txt")"
"$RUN" actuator_parity parity_node --ros-args -p thresholds_file:=/nonexistent.yaml > "$IT_TMP/bad2.txt" 2>&1
rc=$?
check "missing thresholds file refused (exit 2, names the file)" test "$rc" -eq 2 -a -n "$(grep 'nonexistent.yaml' "$IT_TMP/bad2.txt")"
left=$(pgrep -f "$IT_TMP" || true)
check "no leftover processes" test -z "$left"
summary
