#!/usr/bin/env bash
# Idempotent set-up of the maglev workspace: a virtual environment inside the
# repository with the pinned ROS 2 wheels, the fixes those wheels need to build
# an interface package, the `ros2` command, and a colcon build of src/.
# Every step is skipped when its inputs have not changed since it last ran, so
# a second run finishes in seconds.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="$ROOT/.venv"
STAMPS="$VENV/.maglev-stamps"
STEP_TOTAL=5
CURRENT_STEP=""

step() {
  CURRENT_STEP="$2"
  printf '[setup %s/%s] %s\n' "$1" "$STEP_TOTAL" "$2"
}

on_error() {
  local status=$?
  printf '\n[setup] FAILED at step "%s" (exit %s). The output above says why;\n' "$CURRENT_STEP" "$status" >&2
  printf '[setup] fix it and run the command again: finished steps are skipped.\n' >&2
  exit "$status"
}
trap on_error ERR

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

step 1 "virtual environment in .venv"
if [[ ! -x "$VENV/bin/python" ]] || ! "$VENV/bin/python" -c 'import sys' 2>/dev/null; then
  PYTHON="$(find_python)"
  rm -rf "$VENV"
  "$PYTHON" -m venv "$VENV"
  "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check --upgrade pip
fi
PIP=("$VENV/bin/python" -m pip --disable-pip-version-check)

step 2 "pinned packages from requirements.txt"
REQ_HASH="$(tree_hash requirements.txt)"
if ! up_to_date requirements "$REQ_HASH"; then
  "${PIP[@]}" install --progress-bar on -r "$ROOT/requirements.txt"
  "${PIP[@]}" check >/dev/null
  mark_done requirements "$REQ_HASH"
fi

step 3 "fix the CMake exports of the ROS wheels"
PATCH_HASH="$REQ_HASH-$(tree_hash scripts/fix_wheel_cmake.py)"
if ! up_to_date cmake-fix "$PATCH_HASH"; then
  "$VENV/bin/python" "$ROOT/scripts/fix_wheel_cmake.py" "$VENV"
  mark_done cmake-fix "$PATCH_HASH"
fi

step 4 "the ros2 command (tools/maglev_ros2)"
FRONT_HASH="$(tree_hash tools/maglev_ros2/pyproject.toml)"
if ! up_to_date ros2-front "$FRONT_HASH" || [[ ! -x "$VENV/bin/ros2" ]]; then
  "${PIP[@]}" install --quiet --no-deps --no-build-isolation -e "$ROOT/tools/maglev_ros2"
  mark_done ros2-front "$FRONT_HASH"
fi

step 5 "colcon build of src/ into ros_ws/install"
BUILD_HASH="$REQ_HASH-$(tree_hash src ros_ws/colcon_defaults.yaml)"
if ! up_to_date colcon "$BUILD_HASH" || [[ ! -f "$ROOT/ros_ws/install/local_setup.bash" ]]; then
  # shellcheck source=scripts/env.sh
  MAGLEV_ENV_SKIP_WORKSPACE=1 source "$ROOT/scripts/env.sh"
  # byte-compiling on: setuptools otherwise warns on stderr, which colcon echoes in full
  (cd "$ROOT/ros_ws" && env -u PYTHONDONTWRITEBYTECODE COLCON_DEFAULTS_FILE="$ROOT/ros_ws/colcon_defaults.yaml" colcon build \
    --cmake-args -DPython3_EXECUTABLE="$VENV/bin/python" -DBUILD_TESTING=OFF)
  for package in "$ROOT"/src/*/package.xml; do
    package="$(basename "$(dirname "$package")")"
    [[ -d "$ROOT/ros_ws/install/$package" ]] || { echo "[setup] colcon did not install $package" >&2; false; }
  done
  mark_done colcon "$BUILD_HASH"
fi
trap - ERR
echo "[setup] ready: run 'source scripts/env.sh' to put ros2 and the maglev nodes on your shell."
