#!/usr/bin/env bash
# Launch-free integration test of actuator_sim's nodes: sim_node, bag_recorder, sim_param.
# Real processes through ros2_ws/run, isolated ROS_DOMAIN_ID, waits on topics and logs.
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
BAG="$IT_TMP/bag"

json() { python3 -c "import json,sys; d=json.load(open('$1')); sys.exit(0 if ($2) else 1)"; }

# 1. recorder first, then the simulator, which waits until the recorder's subscription matched
start recorder "$RUN" actuator_sim bag_recorder --ros-args -p output:="$BAG"
check "recorder is up" wait_log recorder "recording to" 30
start sim "$RUN" actuator_sim sim_node --ros-args -p wait_for_subscribers:=1 \
  -p profile:=sine -p profile_amplitude:=0.003
check "measurements arrive" probe wait /actuator/measurements --timeout 30

# 2. rate and channel names
probe rate /actuator/measurements --seconds 3 > "$IT_TMP/rate.json"
log "rate: $(cut -c1-200 "$IT_TMP/rate.json")"
# 1 kHz in sample time; the arrival rate (wall clock, in the log line above) is not checked:
# it depends on the machine's load, and graph_benchmark measures it (ekf_node_test's 2-s arrival
# window failed a fresh-clone CI run on 2026-12-23 with every stamp right)
check "1 kHz in sample time: 995-1005 frames per second of stamps" json "$IT_TMP/rate.json" \
  "995 <= d['stamp_rate_hz'] <= 1005 and d['count'] >= 100"
check "stamps 1 ms apart, none reordered" json "$IT_TMP/rate.json" "d['stamp_steps_ns'] == [1000000] and d['reordered'] == 0"
EXPECTED="['U1','U2','U3','U4','i1','i2','i3','i4','yS1','yS2','yS3','yS4','pA1','pB1','pA2','pB2','pS1','pR1','pS2','pR2','x_ram','v_ram','x_cmd']"
check "channel names of the contract" json "$IT_TMP/rate.json" "d['names'] == $EXPECTED"

# 3. a fault injected at run time shows in the measurements
check "set sensor bias lane 1" "$RUN" actuator_sim sim_param set /sim_node fault.sensor_bias.lane1 1.0
check "LVDT 1 reads +1 V above the others" probe until /actuator/measurements \
  --expr "0.9 < yS1 - (yS2 + yS3 + yS4) / 3 < 1.1" --window 200 --timeout 10

# 4. an out-of-range value is refused with a reason and changes nothing
"$RUN" actuator_sim sim_param set /sim_node fault.sensor_bias.lane1 50.0 >"$IT_TMP/refused.txt" 2>&1
rc=$?
check "out-of-range value refused (exit 1)" test "$rc" -eq 1
check "refusal gives the range" grep -q "out of range" "$IT_TMP/refused.txt"
log "refusal: $(cat "$IT_TMP/refused.txt")"
check "parameter unchanged" test "$("$RUN" actuator_sim sim_param get /sim_node fault.sensor_bias.lane1)" = "1.0"
check "bias unchanged in the data" probe until /actuator/measurements \
  --expr "0.9 < yS1 - (yS2 + yS3 + yS4) / 3 < 1.1" --window 100 --timeout 5

# 4b. a run-time scenario that cannot be loaded, and a recorder output that exists, are refused
# with the reason; the run and the recording go on (the fusion graph test switches both per case)
"$RUN" actuator_sim sim_param set /sim_node scenario /nonexistent.yaml >"$IT_TMP/refused2.txt" 2>&1
rc=$?
log "refusal: $(cat "$IT_TMP/refused2.txt")"
check "missing scenario set at run time: refused (exit 1), the file named" \
  test "$rc" -eq 1 -a -n "$(grep 'scenario: .*nonexistent.yaml' "$IT_TMP/refused2.txt")"
"$RUN" actuator_sim sim_param set /bag_recorder output "$BAG" >"$IT_TMP/refused3.txt" 2>&1
rc=$?
log "refusal: $(cat "$IT_TMP/refused3.txt")"
check "recorder output that exists: refused (exit 1), as it exists" \
  test "$rc" -eq 1 -a -n "$(grep 'already exists' "$IT_TMP/refused3.txt")"
check "the run goes on (bias still there)" probe until /actuator/measurements \
  --expr "0.9 < yS1 - (yS2 + yS3 + yS4) / 3 < 1.1" --window 100 --timeout 5

# 5. a hard fault by its string value; a coil break by bool
check "set hard fault lane 2" "$RUN" actuator_sim sim_param set /sim_node fault.sensor_hard.lane2 "+10V"
check "LVDT 2 stuck at +10 V" probe until /actuator/measurements --expr "yS2 == 10.0" --window 50 --timeout 10
check "set coil break coil 4" "$RUN" actuator_sim sim_param set /sim_node fault.coil_break.coil4 true
check "coil 4 current drops to zero" probe until /actuator/measurements --expr "abs(i4) < 0.003" --window 200 --timeout 10

# 6. SIGINT: clean exits; the bag holds every published sample
stop sim INT; check "sim exits 0 on SIGINT (code $IT_RC)" test "$IT_RC" -eq 0
published=$(grep -Eo 'after [0-9]+ samples' "$IT_TMP/sim.log" | grep -Eo '[0-9]+')
stop recorder INT; check "recorder exits 0 on SIGINT (code $IT_RC)" test "$IT_RC" -eq 0
log "recorder: $(tr '\n' ' ' < "$IT_TMP/recorder.log" | grep -o 'bag_recorder: wrote.*')"
recorded=$(grep -Eo '/actuator/measurements: [0-9]+' "$IT_TMP/recorder.log" | grep -Eo '[0-9]+$')
log "published $published, recorded $recorded"
check "recorder wrote every published sample" test "${recorded:-0}" -eq "${published:-1}"
"$RUN" actuator_sim bag_summary --json "$BAG" > "$IT_TMP/summary.json"
check "rosbags reads all of them, no gaps" json "$IT_TMP/summary.json" \
  "d['measurements']['samples'] == ${published:-0} and d['measurements']['gaps'] == 0 and d['measurements']['reordered_or_duplicate'] == 0"
check "ground truth recorded with the faults" json "$IT_TMP/summary.json" \
  "{'fault.sensor_bias.1', 'fault.sensor_hard.2', 'fault.coil_break.4'} <= set(d['faults'])"
mcap_count() {
  python3 - "$1" <<'PY'
import glob, sys
from mcap.reader import make_reader
n = 0
for f in glob.glob(sys.argv[1] + "/*.mcap"):
    with open(f, "rb") as fh:
        n += sum(1 for _, ch, _ in make_reader(fh).iter_messages() if ch.topic == "/actuator/measurements")
print(n)
PY
}
check "independent mcap reader agrees" test "$(mcap_count "$BAG")" -eq "${published:-0}"

# 7. fast mode with /clock, sqlite3 storage on request, SIGTERM
start recorder2 "$RUN" actuator_sim bag_recorder --ros-args -p output:="$IT_TMP/bag2" -p storage:=sqlite3 \
  -p topics:="['/actuator/measurements', '/clock']"
check "recorder 2 is up" wait_log recorder2 "recording to" 30
# starts once both the recorder and the probe below are matched
start simfast "$RUN" actuator_sim sim_node --ros-args -p real_time_factor:=0.0 -p wait_for_subscribers:=2
check "fast mode publishes" probe wait /actuator/measurements --timeout 30
stop simfast TERM; check "sim exits 0 on SIGTERM (code $IT_RC)" test "$IT_RC" -eq 0
stop recorder2 TERM; check "recorder 2 exits 0 on SIGTERM (code $IT_RC)" test "$IT_RC" -eq 0
fast=$(grep -Eo 'after [0-9]+ samples' "$IT_TMP/simfast.log" | grep -Eo '[0-9]+')
"$RUN" actuator_sim bag_summary --json "$IT_TMP/bag2" > "$IT_TMP/summary2.json"
check "sqlite3 bag with measurements and /clock" json "$IT_TMP/summary2.json" \
  "d['topics']['/actuator/measurements']['count'] == ${fast:-0} and d['topics']['/clock']['count'] > 0 and list((__import__('pathlib').Path('$IT_TMP/bag2')).glob('*.db3'))"
log "fast mode: ${fast:-0} samples"

# 8. bad configuration: a missing scenario file is refused at start with exit code 2
"$RUN" actuator_sim sim_node --ros-args -p scenario:=/nonexistent.yaml > "$IT_TMP/bad.txt" 2>&1
rc=$?
check "missing scenario: exit 2 with a message" test "$rc" -eq 2 -a -n "$(grep 'does not exist' "$IT_TMP/bad.txt")"

# 9. demands from a ROS topic (profile "topic"); bad start-up parameters are refused (exit 2)
start simtopic "$RUN" actuator_sim sim_node --ros-args -p profile:=topic
check "topic-driven sim publishes" probe wait /actuator/measurements --timeout 30
start demand python3 "$IT_DIR/probe.py" publish /actuator/demand --value 0.004 --seconds 20
check "ram follows the demand topic to 4 mm" probe until /actuator/measurements \
  --expr "abs(x_cmd - 0.004) < 1e-9 and abs(x_ram - 0.004) < 3e-4" --window 100 --timeout 15
stop demand INT
stop simtopic INT; check "topic-driven sim exits 0" test "$IT_RC" -eq 0
"$RUN" actuator_sim sim_node --ros-args -p rate:=0.0 > "$IT_TMP/bad2.txt" 2>&1
rc=$?
check "rate 0 refused at start: exit 2 with the range" test "$rc" -eq 2 -a -n "$(grep 'out of range Min: 10.0' "$IT_TMP/bad2.txt")"

# 10. nothing left running
left=$(pgrep -f "$IT_TMP" || true)
check "no leftover processes" test -z "$left"
summary
