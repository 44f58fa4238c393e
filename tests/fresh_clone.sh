#!/usr/bin/env bash
# The test command on fresh clones, as CI runs it: tests/fresh_clone.sh [N] [REV] [--busy]
#   N runs one after the other (default 1) of REV (default HEAD) of this repository, each cloned
#   into a new temporary directory and run in a clean environment (env -i: only HOME, a PATH
#   with python3 and CI=true; nothing of the calling shell, whose PYTHONPATH or numba cache
#   would otherwise leak into the run). One line per run: exit code, seconds, checks.
#   Logs: /tmp/fresh_clone_<REV>_<HHMMSS>.log (named by the run's start: a later call does not
#   overwrite them). Run nothing else meanwhile for timing figures.
set -u
n=${1:-1}; rev=${2:-HEAD}; shift $(( $# < 2 ? $# : 2 ))
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
sha=$(git -C "$repo" rev-parse --short "$rev") || exit 2
py_dir="$(dirname "$(command -v python3)")"  # with pyenv, its shims and (beside them) bin
clean_path="$py_dir:$(dirname "$py_dir")/bin:/usr/local/bin:/usr/bin:/bin"
for i in $(seq 1 "$n"); do
  d=$(mktemp -d)
  git clone -q "$repo" "$d/c" && git -C "$d/c" checkout -q "$sha"
  s=$(date +%s)
  log="/tmp/fresh_clone_${sha}_$(date +%H%M%S).log"
  (cd "$d/c" && env -i HOME="$HOME" PATH="$clean_path" CI=true bash tests/run_all.sh "$@") > "$log" 2>&1
  rc=$?
  echo "run $i of $n at $sha${1:+ ($1)}: exit $rc, $(( $(date +%s) - s )) s, $(grep -E '^all: ' "$log"), log $log"
  rm -rf "$d"
done
