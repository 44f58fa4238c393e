#!/usr/bin/env bash
# NOT a test: an ad hoc probe (kept for whoever takes up docs/fusion.md "Open"). The healthy case
# of fusion_graph_test with the restarted ekf_node stopped (SIGSTOP) for STALL seconds once it
# runs, then continued: a starved node, as under heavy load, whose measurement history (5 s)
# overflows while it is stopped. Prints what fusion_node decided and ekf_node's filter restarts.
#   tests/integration/restart_stall_probe.sh STALL [DELAY]   (DELAY: s after "running filters")
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
STALL=${1:-6}; DELAY=${2:-1}
{ echo "name: stall"; echo "duration: 40.0"; echo "seed: 9"
  echo "profile: {type: pilot, amplitude: 0.01, bandwidth: 2.0, mean_interval: 0.6}"; } > "$IT_TMP/h.yaml"
start ekf "$RUN" actuator_ekf ekf_node
start parity "$RUN" actuator_parity parity_node
start fusion "$RUN" fdi_fusion fusion_node
wait_log ekf "running filters" 60 && wait_log parity "families" 60 && wait_log fusion "coupling scheme" 60
start sim "$RUN" actuator_sim sim_node --ros-args -p scenario:="$IT_TMP/h.yaml" -p publish_clock:=true \
  -p wait_for_subscribers:=2 \
  -p "wait_for_topics:=['/parity/residuals', '/ekf/ddv/estimates', '/fdi/ekf_gating', '/fdi/parity_model']"
probe until /ekf/ddv/estimates --expr "accepted >= 5000" --window 1 --timeout 60
start watch python3 "$IT_DIR/decision_watch.py" --until-signal --timeout 150 --out "$IT_TMP/w.json"
wait_log watch "first frame" 30
stop ekf KILL
mv "$IT_TMP/ekf.log" "$IT_TMP/killed-ekf.log"
start ekf "$RUN" actuator_ekf ekf_node
wait_log ekf "running filters" 60
sleep "$DELAY"
kill -STOP "${IT_PIDS[ekf]}"; log "ekf_node stopped for $STALL s"
sleep "$STALL"
kill -CONT "${IT_PIDS[ekf]}"; log "ekf_node continued"
wait_log sim "stopped at t = 40" 120
sleep 2
stop watch INT
echo "STALL=$STALL DELAY=$DELAY decided: $(head -c 400 "$IT_TMP/w.json")"
echo "  fusion: $(grep -o 'decision: .*' "$IT_TMP/fusion.log" | tail -n 3 | cut -c1-300 | tr '\n' ';')"
echo "  ekf: $(grep -o 'filters restarted.*' "$IT_TMP/ekf.log" | head -n 4 | cut -c1-250 | tr '\n' ';')"
IT_KEEP=1
