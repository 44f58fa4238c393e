# Shared helpers of the launch-free shell integration tests. Source it from a test script.
#  - isolation: a free ROS_DOMAIN_ID per test run, discovery on localhost only
#  - processes: start NAME cmd... / stop NAME [SIG] (exit code) / wait_log NAME REGEX [TIMEOUT]
#  - checks: check "description" cmd... ; summary prints "N passed, N failed" and sets the exit code
#  - cleanup on exit, also when a test fails: SIGINT, then SIGKILL, then stale Fast DDS shm files
set -uo pipefail
IT_DIR="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$IT_DIR/../.." && pwd)"
RUN="$ROOT/ros2_ws/run"
# shellcheck disable=SC1091
source "$ROOT/ros2_ws/env.sh"
IT_START=$(date +%s)
IT_TMP=$(mktemp -d "${TMPDIR:-/tmp}/fdi_it.XXXXXX")
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
# domain ids 1..100, from the PID so that concurrent runs rarely collide
export ROS_DOMAIN_ID=$(( 1 + ($$ % 100) ))
declare -A IT_PIDS=()
IT_PASS=0
IT_FAIL=0

log() { printf '[%s %s] %s\n' "$(basename "$0")" "$(date +%H:%M:%S.%N | cut -c1-12)" "$*" >&2; }

start() {  # start NAME cmd args...: background process, output in $IT_TMP/NAME.log
  local name=$1; shift
  "$@" >"$IT_TMP/$name.log" 2>&1 &
  IT_PIDS[$name]=$!
  log "started $name (pid ${IT_PIDS[$name]}): $*"
}

stop() {  # stop NAME [SIGNAL]: signal, wait up to 15 s; the exit code is left in IT_RC
  local name=$1 sig=${2:-INT} pid=${IT_PIDS[$1]}
  kill -s "$sig" "$pid" 2>/dev/null
  for _ in $(seq 150); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
  if kill -0 "$pid" 2>/dev/null; then
    log "$name did not stop on SIG$sig within 15 s: killing"
    kill -KILL "$pid" 2>/dev/null
  fi
  wait "$pid" 2>/dev/null; IT_RC=$?
  unset "IT_PIDS[$name]"
  log "$name exited with code $IT_RC"
  # a hung middleware teardown is ended by the node's watchdog with its own exit code: said here
  grep -q "middleware teardown did not finish" "$IT_TMP/$name.log" 2>/dev/null &&
    log "$name: its teardown hung; its watchdog ended it (where the threads were: its log)"
  if [ "$IT_RC" -ne 0 ]; then  # the test command's output is often all that is kept: say why here
    [ "$IT_RC" -gt 128 ] && log "$name: code $IT_RC is death by signal $((IT_RC - 128)) ($(kill -l $((IT_RC - 128)) 2>/dev/null))"
    log "$name: last lines of its log:"; tail -n 15 "$IT_TMP/$name.log" | sed "s/^/    /" >&2
  fi
}

wait_log() {  # wait_log NAME REGEX [TIMEOUT [FROM]]: wait until the log of NAME matches (in its
  # lines after line FROM, a log_lines count taken before what the check waits for)
  local name=$1 re=$2 timeout=${3:-20} from=${4:-0} t=0
  # (grep on a process substitution: in a pipeline under pipefail, tail's SIGPIPE when grep -q
  # ends early would fail a match)
  while ! grep -Eq "$re" <(tail -n +$((from + 1)) "$IT_TMP/$name.log" 2>/dev/null); do
    t=$((t + 1)); [ "$t" -gt $((timeout * 10)) ] && return 1
    sleep 0.1
  done
}

log_lines() { wc -l < "$IT_TMP/$1.log"; }  # log_lines NAME: its log's lines so far (wait_log's FROM)

probe() { python3 "$IT_DIR/probe.py" "$@"; }
probe_diag() { python3 "$IT_DIR/diag_wait.py" "$@"; }  # probe_diag STATUS_NAME REGEX [TIMEOUT]

check() {  # check "what" cmd args...: counted and logged; returns the command's success
  local what=$1; shift
  if "$@"; then IT_PASS=$((IT_PASS + 1)); log "PASS $what"
  else IT_FAIL=$((IT_FAIL + 1)); log "FAIL $what"; return 1; fi
}

# known_gap "what" "why" cmd...: a check the system does not pass yet, for a stated reason (an
# expected failure, like pytest's xfail): a failure is logged as KNOWN GAP and not counted, a pass
# is counted and logged as closing the gap (then make it an ordinary check)
IT_GAPS=0
known_gap() {
  local what=$1 why=$2; shift 2
  if "$@"; then IT_PASS=$((IT_PASS + 1)); log "PASS $what (a known gap: it held this time)"
  else IT_GAPS=$((IT_GAPS + 1)); log "KNOWN GAP (not counted) $what: $why"; fi
}

it_cleanup() {
  local name
  for name in "${!IT_PIDS[@]}"; do kill -INT "${IT_PIDS[$name]}" 2>/dev/null; done
  for name in "${!IT_PIDS[@]}"; do
    for _ in $(seq 50); do kill -0 "${IT_PIDS[$name]}" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "${IT_PIDS[$name]}" 2>/dev/null
  done
  python3 "$IT_DIR/shm_clean.py" --since "$IT_START" || true
  if [ "$IT_FAIL" -gt 0 ] || [ "$IT_GAPS" -gt 0 ] || [ "${IT_KEEP:-0}" = 1 ]; then  # a known gap's too
    log "logs kept in $IT_TMP"; for f in "$IT_TMP"/*.log; do [ -f "$f" ] && { echo "--- $f"; tail -n 30 "$f"; } >&2; done
  else
    rm -rf "$IT_TMP"
  fi
}
trap it_cleanup EXIT

summary() {
  [ "$IT_GAPS" -gt 0 ] && echo "$(basename "$0"): $IT_GAPS known gap(s) not counted (KNOWN GAP lines above)"
  echo "$(basename "$0"): $IT_PASS passed, $IT_FAIL failed"
  [ "$IT_FAIL" -eq 0 ]
}
