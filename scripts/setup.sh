#!/usr/bin/env bash
# Idempotent set-up of the maglev workspace: a virtual environment inside the
# repository with the pinned ROS 2 wheels, the fixes those wheels need to build
# an interface package, the `ros2` command, and a colcon build of src/.
# Every step is skipped when its inputs have not changed since it last ran, so
# a second run finishes in seconds. The terminal shows one line per step with
# its time; the tools' output goes to log/setup-<time>.log (printed at the
# end, and its last lines when a step fails). `-v` or MAGLEV_SETUP_VERBOSE=1
# shows the tools' output on the terminal as well.
#   bash scripts/setup.sh [-v]
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="$ROOT/.venv"
STAMPS="$VENV/.maglev-stamps"
SETUP_TOTAL=5
SETUP_VERBOSE="${MAGLEV_SETUP_VERBOSE:-0}"
for arg in "$@"; do
  case "$arg" in
    -v | --verbose) SETUP_VERBOSE=1 ;;
    *) echo "usage: scripts/setup.sh [-v|--verbose]" >&2; exit 2 ;;
  esac
done
# shellcheck source=scripts/setup_lib.sh
source "$ROOT/scripts/setup_lib.sh"

# Hash of a set of files, to decide whether a step must run again.
tree_hash() {
  (cd "$ROOT" && find "$@" -type f -not -path '*/__pycache__/*' -not -name '*.pyc' -print0 \
    | sort -z | xargs -0 sha256sum | sha256sum | cut -d' ' -f1)
}

up_to_date() { [[ -f "$STAMPS/$1" && "$(cat "$STAMPS/$1")" == "$2" ]]; }
mark_done() { mkdir -p "$STAMPS"; printf '%s' "$2" > "$STAMPS/$1"; }

find_python() {
  local candidate
  for candidate in "${MAGLEV_PYTHON:-}" python3.11 python3; do
    [[ -n "$candidate" ]] || continue
    if command -v "$candidate" >/dev/null 2>&1 \
      && "$candidate" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))' 2>/dev/null; then
      command -v "$candidate"
      return 0
    fi
  done
  echo "[setup] Python 3.11 is required (the ROS 2 Kilted wheels are built for CPython 3.11)." >&2
  echo "[setup] Install it, or point MAGLEV_PYTHON at a python3.11 executable." >&2
  return 1
}

venv_current() { [[ -x "$VENV/bin/python" ]] && "$VENV/bin/python" -c 'import sys'; }
make_venv() {
  local python
  python="$(find_python)"
  rm -rf "$VENV"
  "$python" -m venv "$VENV"
  "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check --upgrade pip
}

PIP=("$VENV/bin/python" -m pip --disable-pip-version-check)
REQ_HASH="$(tree_hash requirements.txt)"
requirements_current() { up_to_date requirements "$REQ_HASH"; }
install_requirements() {
  local progress=off
  if [[ "$SETUP_VERBOSE" == 1 ]]; then progress=on; fi
  "${PIP[@]}" install --progress-bar "$progress" -r "$ROOT/requirements.txt"
  "${PIP[@]}" check
  mark_done requirements "$REQ_HASH"
}

PATCH_HASH="$REQ_HASH-$(tree_hash scripts/fix_wheel_cmake.py)"
cmake_fix_current() { up_to_date cmake-fix "$PATCH_HASH"; }
fix_cmake() {
  "$VENV/bin/python" "$ROOT/scripts/fix_wheel_cmake.py" "$VENV"
  mark_done cmake-fix "$PATCH_HASH"
}

FRONT_HASH="$(tree_hash tools/maglev_ros2/pyproject.toml)"
ros2_current() { up_to_date ros2-front "$FRONT_HASH" && [[ -x "$VENV/bin/ros2" ]]; }
install_ros2() {
  "${PIP[@]}" install --quiet --no-deps --no-build-isolation -e "$ROOT/tools/maglev_ros2"
  mark_done ros2-front "$FRONT_HASH"
}

BUILD_HASH="$REQ_HASH-$(tree_hash src ros_ws/colcon_defaults.yaml)"
build_current() { up_to_date colcon "$BUILD_HASH" && [[ -f "$ROOT/ros_ws/install/local_setup.bash" ]]; }
colcon_build() {
  local package
  # shellcheck source=scripts/env.sh
  MAGLEV_ENV_SKIP_WORKSPACE=1 source "$ROOT/scripts/env.sh"
  # byte-compiling on: setuptools otherwise warns on stderr, which colcon echoes in full
  (cd "$ROOT/ros_ws" && env -u PYTHONDONTWRITEBYTECODE COLCON_DEFAULTS_FILE="$ROOT/ros_ws/colcon_defaults.yaml" colcon build \
    --cmake-args -DPython3_EXECUTABLE="$VENV/bin/python" -DBUILD_TESTING=OFF)
  for package in "$ROOT"/src/*/package.xml; do
    package="$(basename "$(dirname "$package")")"
    [[ -d "$ROOT/ros_ws/install/$package" ]] || { echo "[setup] colcon did not install $package"; false; }
  done
  # numba compiles on first use and caches next to the installed module: do it once here
  local pure=""  # the installed pure packages the compiled code imports
  for package in maglev_common maglev_control maglev_sim maglev_monitor; do
    pure+="$ROOT/ros_ws/install/$package/lib/python3.11/site-packages:"
  done
  PYTHONPATH="$pure" "$VENV/bin/python" -c 'from maglev_monitor.dn import compile_kernels; compile_kernels()'
  PYTHONPATH="$pure" "$VENV/bin/python" -c 'from maglev_control.pid_kernel import warm_up; warm_up()'
  PYTHONPATH="$pure" "$VENV/bin/python" -c 'from maglev_sim.replies import warm_up; warm_up()'
  mark_done colcon "$BUILD_HASH"
}

# Plain commands: a failing step returns non-zero and `set -e` ends the script.
SETUP_START="$(_setup_now_us)"
setup_log_open "$ROOT/log"
run_step 1 "virtual environment in .venv" venv_current make_venv
run_step 2 "pinned packages from requirements.txt" requirements_current install_requirements
run_step 3 "fix the CMake exports of the ROS wheels" cmake_fix_current fix_cmake
run_step 4 "the ros2 command (tools/maglev_ros2)" ros2_current install_ros2
run_step 5 "colcon build of src/ into ros_ws/install" build_current colcon_build
echo "[setup] ready in $(_setup_elapsed "$SETUP_START") (log: ${SETUP_LOG#"$ROOT"/});" \
  "'source scripts/env.sh' puts ros2 and the maglev nodes on your shell."
