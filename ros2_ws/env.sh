# Source me: `source ros2_ws/env.sh` puts this shell in the workspace environment
# (venv, ROS 2 Jazzy, the built packages). Run ros2_ws/setup.sh once before.
_fdi_ws="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
_fdi_flags=$-  # the setup scripts of ROS and colcon are not 'set -u' clean
set +u
if [ ! -x "$_fdi_ws/.venv/bin/python" ]; then
  echo "env.sh: no environment yet; run $_fdi_ws/setup.sh first" >&2
  case $_fdi_flags in *u*) set -u ;; esac
  return 1 2>/dev/null || exit 1
fi
if [ -f /opt/ros/jazzy/setup.bash ] && [ -z "${ROS_DISTRO:-}" ]; then
  # shellcheck disable=SC1091
  source /opt/ros/jazzy/setup.bash
fi
# shellcheck disable=SC1091
VIRTUAL_ENV_DISABLE_PROMPT=${VIRTUAL_ENV_DISABLE_PROMPT:-1} source "$_fdi_ws/.venv/bin/activate"
# The ROS wheels keep their ament index (message packages, rmw) under the venv prefix.
case ":${AMENT_PREFIX_PATH:-}:" in
  *":$VIRTUAL_ENV:"*) ;;
  *) export AMENT_PREFIX_PATH="$VIRTUAL_ENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}" ;;
esac
if [ -f "$_fdi_ws/install/setup.bash" ]; then
  # shellcheck disable=SC1091
  source "$_fdi_ws/install/setup.bash"
fi
export RMW_IMPLEMENTATION="${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}"
# One OpenBLAS kernel family for numpy's copy of OpenBLAS and scipy's (whose LAPACK the numba
# kernels call). Symptom: in a clean environment (env -i) the EKF's kernel = reference test
# failed for its two diverging fault cases (coil break, current sensor: 2960897.8 against
# 2960888.6), while it passed in this machine's usual shell, which sets OPENBLAS_CORETYPE=Haswell.
# Cause: each DYNAMIC_ARCH build picks its kernels from the CPU by itself, the two builds need
# not pick the same, and a different summation order grows to O(1) in a diverging filter
# (docs/kernels.md). Safe: Haswell's kernels need AVX2 only (set only when the CPU has it), a
# value given by the user is kept, and the nodes and the references then compute alike.
if [ -z "${OPENBLAS_CORETYPE:-}" ] && grep -qw avx2 /proc/cpuinfo 2>/dev/null; then
  export OPENBLAS_CORETYPE=Haswell
fi
export FDI_WS="$_fdi_ws"
# numba's on-disk cache of the compiled kernels (warmed by setup.sh): one place for every tree
export NUMBA_CACHE_DIR="${NUMBA_CACHE_DIR:-$_fdi_ws/.numba_cache}"
# the nominal parity design, made once per code version (actuator_parity.design_cache)
export FDI_CACHE_DIR="${FDI_CACHE_DIR:-$_fdi_ws/.design_cache}"
unset _fdi_ws
case $_fdi_flags in *u*) set -u ;; esac
unset _fdi_flags
