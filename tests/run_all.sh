#!/usr/bin/env bash
# The project's test command (README): set-up, lint, unit tests (beside the launch-free
# integration tests), the CI-sized evaluation suite with its thresholds.
# Works on a fresh clone: ros2_ws/setup.sh installs everything it needs.
#
#   bash tests/run_all.sh            the test command (README; CI runs it)
#   bash tests/run_all.sh --busy     the same with one core kept busy by a spinning process the
#                                    whole time: the live tests assert in sample time and must
#                                    pass on a busy machine too
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
if [ "${1:-}" = "--busy" ]; then
  python3 -c 'while True: pass' &
  burner=$!
  trap 'kill "$burner" 2>/dev/null' EXIT
  echo "== one core kept busy (pid $burner) for the whole run"
elif [ -n "${1:-}" ]; then
  echo "usage: bash tests/run_all.sh [--busy]" >&2; exit 2
fi
T0=$SECONDS
at() { printf '%d:%02d' $(((SECONDS - T0) / 60)) $(((SECONDS - T0) % 60)); }  # time since the start
"$ROOT/ros2_ws/setup.sh" || { echo "setup failed"; exit 1; }
echo "== set-up done at $(at)"
# shellcheck disable=SC1091
source "$ROOT/ros2_ws/env.sh"
status=0
passed=0
failed=0
failures=$(mktemp)  # one line per failed check, printed again at the end (CI shows the tail)

echo "== ruff"
if ruff check --quiet src tests benchmarks; then echo "ruff: clean"
else status=1; echo "ruff: findings above"; echo "ruff: findings (see above)" >> "$failures"; fi

# The unit tests run beside the integration tests: the command took 10.5-11.4 min on a fresh
# clone instead of 12.6-13.8 (2026-12-16), and the live tests, which assert in sample time, run
# on a busy machine every time (as a node graph on board shares its computer). Their output
# follows the integration tests'. Two pytest workers, a test file each at a time (--dist
# loadfile: a module's fixtures are made once): the graph of the integration tests leaves part
# of a core idle, and the unit lane was the command's critical path (2026-12-24, fresh clone:
# 580 s of pytest in one process beside the integration tests' 485 s; on a quiet machine 474 s
# in one process, 293 s in two).
# The evaluation suite (one worker, 0.5 min) runs in whichever lane ends first: which one that
# is differs from machine to machine (2026-12-23: the unit tests 9.2 min against 7.9 min of
# integration tests here, the project's CI both some 9.5 min), and the suite after the longer
# lane made the command 0.5 min longer.
echo "== unit tests (pytest, two workers) beside the integration tests; the evaluation suite (one worker) in the lane that ends first"
xml=$(mktemp); lane_times=$(mktemp); unit_log=$(mktemp); unit_rc=$(mktemp); eval_log=$(mktemp); eval_rc=$(mktemp)
claimed=$(mktemp -u)  # made by the first lane that takes the evaluation suite (mkdir: atomic)
evaluation() {  # evaluation LANE: the CI-sized suite, unless the other lane took it
  mkdir "$claimed" 2>/dev/null || return 0
  "$ROOT/ros2_ws/run" fdi_fusion fdi_evaluate "$ROOT/src/fdi_fusion/suites/ci.yaml" --jobs 1 \
    --out "$(mktemp -d)" > "$eval_log" 2>&1
  echo $? > "$eval_rc"
  echo "evaluation suite (in the $1 lane) ended at $(at)" >> "$lane_times"
}
(
  # --durations: the log shows where the lane's time goes (the lanes end within a minute of
  # each other since the unit tests run on two workers, 2026-12-24)
  python -m pytest tests -q -p no:cacheprovider -n 2 --dist loadfile --durations=12 --junitxml="$xml" > "$unit_log" 2>&1
  echo $? > "$unit_rc"
  echo "unit tests ended at $(at)" >> "$lane_times"
  evaluation "unit tests'"
) &
lane_pid=$!
trap 'kill ${burner:-} 2>/dev/null; pkill -P "$lane_pid" 2>/dev/null; kill "$lane_pid" 2>/dev/null' EXIT

echo "== integration tests (launch-free, real processes)"
for t in "$ROOT"/tests/integration/*_test.sh; do
  out=$(mktemp); started=$SECONDS
  bash "$t" 2>&1 | tee "$out"
  rc=${PIPESTATUS[0]}
  line=$(grep -E '^[^ ]+: [0-9]+ passed, [0-9]+ failed$' "$out" | tail -n 1)
  p=$(echo "$line" | grep -Eo '[0-9]+ passed' | grep -Eo '[0-9]+'); f=$(echo "$line" | grep -Eo '[0-9]+ failed' | grep -Eo '[0-9]+')
  if [ -z "$line" ]; then f=1; p=0; echo "$(basename "$t"): no result line"; fi
  # each FAIL line with the three lines before it (what the test logged just before: a CI log's
  # tail, often all that is kept of a run, then says what the check saw)
  grep -B3 -E '\] FAIL ' "$out" | sed "s/^/$(basename "$t"): /" >> "$failures"
  [ "$rc" -ne 0 ] && ! grep -qE '\] FAIL ' "$out" && echo "$(basename "$t"): exit code $rc" >> "$failures"
  [ "$rc" -ne 0 ] && { status=1; [ "${f:-0}" -eq 0 ] && f=1; }
  passed=$((passed + ${p:-0})); failed=$((failed + ${f:-0}))
  echo "$(basename "$t") took $((SECONDS - started)) s" >> "$lane_times"
  rm -f "$out"
done

echo "== integration tests ended at $(at)"
evaluation "integration tests'"
echo "== unit tests (pytest)"
wait "$lane_pid"
rc=$(cat "$unit_rc"); rc=${rc:-1}
cat "$unit_log"; rm -f "$unit_log" "$unit_rc"
if [ "$rc" -eq 5 ]; then echo "pytest collected no tests: that is a failure"; status=1
  echo "pytest: collected no tests" >> "$failures"; fi
[ "$rc" -ne 0 ] && status=1
read -r up uf < <(python3 - "$xml" 2>>"$failures" <<'PY'
import sys, xml.etree.ElementTree as ET
s = ET.parse(sys.argv[1]).getroot()
s = s if s.tag == "testsuite" else s.find("testsuite")
t, f, e, sk = (int(s.get(k, 0)) for k in ("tests", "failures", "errors", "skipped"))
print(t - f - e - sk, f + e)
for case in s.iter("testcase"):
    if case.find("failure") is not None or case.find("error") is not None:
        print(f"pytest: {case.get('classname')}::{case.get('name')}", file=sys.stderr)
PY
) || { up=0; uf=1; }
rm -f "$xml"
passed=$((passed + up)); failed=$((failed + uf))

echo "== evaluation suite (CI-sized, offline, one worker)"
cat "$eval_log"
if [ "$(cat "$eval_rc")" = 0 ]; then
  passed=$((passed + 1))
else
  status=1; failed=$((failed + 1)); echo "evaluation suite: thresholds missed or suite failed"
  echo "evaluation suite: thresholds missed or suite failed" >> "$failures"
fi

rm -rf "$eval_log" "$eval_rc" "$claimed"
echo "== done at $(at) ($(paste -sd ';' "$lane_times" | sed 's/;/; /g'))"
rm -f "$lane_times"
if [ -s "$failures" ]; then echo "failed:"; sed 's/^/  /' "$failures"; fi
rm -f "$failures"
echo "all: $passed passed, $failed failed"
exit $status
