#!/usr/bin/env bash
# The main job (README): set up, then run the simulated actuator on a fault scenario as a ROS 2
# node graph, show what happens as it happens, record everything to a bag and summarize it.
#
#   ros2_ws/demo.sh [scenario.yaml] [bag directory]
#
# The graph: sim_node + ekf_node + parity_node + fusion_node (adaptive coupling) + bag_recorder +
# sim_monitor (measurements, the faults the scenario injects, the EKF's estimates) +
# decision_monitor (the fault decisions, one line each time one changes); then the recorded bag is
# summarized and analysed offline by fdi_analyze (decisions scored against the ground truth).
# The 1 kHz residual frames are not recorded (fdi_analyze regenerates them from the measurements):
# on two cores the extra load delayed the fusion node's decisions by seconds.
set -euo pipefail
WS="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$WS/.." && pwd)"
"$WS/setup.sh"
# shellcheck disable=SC1091
source "$WS/env.sh"
SCENARIO=${1:-$ROOT/src/actuator_sim/scenarios/demo_faults.yaml}
BAG=${2:-$ROOT/bags/demo_$(date +%Y%m%d_%H%M%S)}
export ROS_AUTOMATIC_DISCOVERY_RANGE=${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}
export ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-$(( 1 + ($$ % 100) ))}
pids=()
cleanup() { for p in "${pids[@]}"; do kill -INT "$p" 2>/dev/null || true; done; wait 2>/dev/null || true; }
trap cleanup EXIT INT TERM

echo "scenario $SCENARIO -> bag $BAG (ROS_DOMAIN_ID=$ROS_DOMAIN_ID)"
"$WS/run" actuator_sim bag_recorder --ros-args -p output:="$BAG" \
  -p topics:="['/actuator/measurements', '/actuator/ground_truth', '/diagnostics', '/ekf/ddv/estimates', '/ekf/cyl1/estimates', '/ekf/cyl2/estimates', '/fdi/decisions', '/fdi/ekf_gating', '/fdi/parity_model']" &
pids+=($!)
"$WS/run" actuator_ekf ekf_node &
pids+=($!)
"$WS/run" actuator_parity parity_node &
pids+=($!)
python3 /tmp/lagprobe.py 60 > /tmp/lagprobe.out 2>&1 &
pids+=($!)
"$WS/run" fdi_fusion fusion_node &
pids+=($!)
"$WS/run" fdi_fusion decision_monitor &
pids+=($!)
"$WS/run" actuator_sim sim_monitor --ros-args -p period:=1.0 -p exit_after_idle:=2.0 -p show_parity:=false &
mon=$!
pids+=($mon)
# the simulator starts once the recorder, the EKF, the parity node and the monitor are subscribed
# and the coupling loop is wired (fusion_node announces /fdi/decisions only then: its first
# frames then reach the nodes at their samples), and exits at the end
"$WS/run" actuator_sim sim_node --ros-args -p scenario:="$SCENARIO" -p wait_for_subscribers:=4 \
  -p "wait_for_topics:=['/parity/residuals', '/ekf/ddv/estimates', '/fdi/ekf_gating', '/fdi/parity_model', '/fdi/decisions']"
wait "$mon" || true
for p in "${pids[@]}"; do kill -INT "$p" 2>/dev/null || true; done
for p in "${pids[@]}"; do wait "$p" || true; done
pids=()
echo
"$WS/run" actuator_sim bag_summary "$BAG"
echo
echo "offline analysis of the same bag (fdi_analyze: the same cores without ROS, scored against the ground truth):"
"$WS/run" fdi_fusion fdi_analyze "$BAG" --quiet --no-plots
