#!/usr/bin/env bash
# Launch-free integration test of the bag path: a live run of sim_node recorded by bag_recorder;
# the bag analysed offline by fdi_analyze and replayed by replay_node into fresh EKF, parity and
# fusion nodes; both give the same decisions (components and classes, isolation times within
# REPLAY_TOLERANCE s of sample time). replay_node refuses a missing bag (exit 2), stops at the end
# of the bag (exit 0), and exits 0 on SIGINT mid-replay.
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
json() { python3 -c "import json,sys; d=json.load(open('$1')); sys.exit(0 if ($2) else 1)"; }
REPLAY_TOLERANCE=0.25
BAG="$IT_TMP/live"

# a live run: LVDT 1 bias at 2 s, leakage of system 1 at 4 s, pilot-like demands
cat > "$IT_TMP/live.yaml" <<'YAML'
name: replay_it
duration: 7.0
seed: 9
profile: {type: pilot, amplitude: 0.01, bandwidth: 2.0, mean_interval: 0.6}
faults:
  - {kind: sensor_bias, lane: 1, magnitude: 0.5, onset: 2.0}
  - {kind: inner_leakage, lane: 1, magnitude: 10.0, onset: 4.0}
YAML
start recorder "$RUN" actuator_sim bag_recorder --ros-args -p output:="$BAG"
# a second recorder, killed with SIGKILL before it closes its bag (no metadata.yaml, an MCAP file
# without its summary): every tool must still open what it holds
start killed "$RUN" actuator_sim bag_recorder --ros-args -p output:="$IT_TMP/killed"
check "recorder up" wait_log recorder "recording" 60
check "second recorder up" wait_log killed "recording" 60
start sim "$RUN" actuator_sim sim_node --ros-args -p scenario:="$IT_TMP/live.yaml" -p publish_clock:=true \
  -p wait_for_subscribers:=1
check "sim runs to the end of the scenario" wait_log sim "stopped at t = 7" 60
stop sim INT
check "sim exits 0" test "$IT_RC" -eq 0
stop killed KILL
stop recorder INT
check "recorder exits 0 on SIGINT (code $IT_RC)" test "$IT_RC" -eq 0
check "the killed recording has no metadata.yaml (as a recorder killed mid-run leaves it)" \
  test ! -e "$IT_TMP/killed/metadata.yaml"
"$RUN" actuator_sim bag_summary "$IT_TMP/killed" > "$IT_TMP/killed.summary" 2>&1
check "bag_summary opens the killed recording (exit 0) and says it is damaged" \
  bash -c "test $? -eq 0 && grep -q '^damaged: ' '$IT_TMP/killed.summary'"
log "killed recording: $(tr '\n' ' ' < "$IT_TMP/killed.summary")"
"$RUN" fdi_fusion fdi_analyze "$IT_TMP/killed" --out "$IT_TMP/killed.analysis" --quiet --no-plots \
  > "$IT_TMP/killed.analyze.log" 2>&1
check "fdi_analyze analyses the killed recording (exit 0)" test $? -eq 0
KILLED_N=$(python3 -c "import json; print(json.load(open('$IT_TMP/killed.analysis/summary.json'))['samples'])")
check "... what it holds: more than 3000 of the 7000 frames ($KILLED_N)" test "${KILLED_N:-0}" -gt 3000
check "the bag holds all 7000 measurement frames" \
  bash -c "'$RUN' actuator_sim bag_summary '$BAG' | grep -q 'measurements: 7000 samples'"

# offline analysis of the bag
check "fdi_analyze exits 0" "$RUN" fdi_fusion fdi_analyze "$BAG" --out "$IT_TMP/analysis" --quiet --no-plots
log "offline: $(python3 -c "import json; d=json.load(open('$IT_TMP/analysis/summary.json')); print([(x['component'], x['class'], round(x['isolated_at'], 3)) for x in d['decisions']])")"
check "offline: the bias and the leak are isolated with the right class (scored against the ground truth)" \
  json "$IT_TMP/analysis/summary.json" "all(f['classified'] for f in d['faults']) and len(d['faults']) == 2"
check "offline: no false decision" json "$IT_TMP/analysis/summary.json" "d['false_decisions'] == []"

# the same bag replayed into the live graph
start ekf "$RUN" actuator_ekf ekf_node
start parity "$RUN" actuator_parity parity_node
start fusion "$RUN" fdi_fusion fusion_node
check "graph up" bash -c "$(declare -f wait_log); IT_TMP='$IT_TMP'; wait_log ekf 'running filters' 60 && \
  wait_log parity families 60 && wait_log fusion 'coupling scheme' 60"
start replay "$RUN" actuator_sim replay_node --ros-args -p bag:="$BAG" -p wait_for_subscribers:=2
check "replay_node stops at the end of the bag" wait_log replay "stopped after 7000 of 7000" 60
stop replay INT
check "replay_node exits 0 at the end" test "$IT_RC" -eq 0
# decisions are latched and /fdi/decisions is transient local: the last frame holds them all
python3 "$IT_DIR/decision_watch.py" --seconds 3 > "$IT_TMP/replayed.json"
log "replayed: $(cat "$IT_TMP/replayed.json")"
same="o = {x['component']: x for x in json.load(open('$IT_TMP/analysis/summary.json'))['decisions']}
r = d['decided']
ok = set(o) == set(r) and all(o[c]['class'] == r[c]['class'] for c in o)
ok = ok and all(abs(o[c]['isolated_at'] - r[c]['isolated_at']) <= $REPLAY_TOLERANCE for c in o)"
check "replayed and offline decisions agree (components, classes, isolation within $REPLAY_TOLERANCE s)" \
  python3 -c "import json, sys; d = json.load(open('$IT_TMP/replayed.json')); $(echo "$same" | sed 's/^/ /' | tr '\n' ';') sys.exit(0 if ok else 1)"
for n in fusion parity ekf; do
  stop "$n" INT
  check "$n exits 0 on SIGINT (code $IT_RC)" test "$IT_RC" -eq 0
done

start replay3 "$RUN" actuator_sim replay_node --ros-args -p bag:="$IT_TMP/killed" -p rate:=0.0
check "replay_node replays the killed recording to its end (exit 0)" \
  wait_log replay3 "stopped after $KILLED_N of $KILLED_N measurement frames" 60
stop replay3 INT
check "... and exits 0 (code $IT_RC)" test "$IT_RC" -eq 0

# replay_node: bad input and SIGINT mid-replay
"$RUN" actuator_sim replay_node --ros-args -p bag:="$IT_TMP/no_such_bag" > "$IT_TMP/missing.log" 2>&1
check "replay_node refuses a missing bag with exit 2" test $? -eq 2
check "... saying so" grep -q "no such bag" "$IT_TMP/missing.log"
mkdir -p "$IT_TMP/not_a_bag"
"$RUN" actuator_sim replay_node --ros-args -p bag:="$IT_TMP/not_a_bag" > "$IT_TMP/notbag.log" 2>&1
check "replay_node refuses a directory without metadata.yaml (exit 2, reason)" \
  bash -c "test $? -eq 2 && grep -q 'not a rosbag2 directory' '$IT_TMP/notbag.log'"
start replay2 "$RUN" actuator_sim replay_node --ros-args -p bag:="$BAG" -p rate:=0.5
check "a second replay starts" wait_log replay2 "replaying" 30
stop replay2 INT
check "replay_node exits 0 on SIGINT mid-replay" test "$IT_RC" -eq 0
left=$(pgrep -f "$IT_TMP" || true)
check "no leftover processes" test -z "$left"
summary
