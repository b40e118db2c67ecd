# Puts the maglev environment on the current shell: the repository's virtual
# environment (rclpy, colcon, the `ros2` command), the ament prefix of the
# ROS 2 wheels, and the built workspace ros_ws/install.
#   source scripts/env.sh
# Run scripts/setup.sh (or ./dev setup) first.

_maglev_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
_maglev_venv="$_maglev_root/.venv"
if [[ ! -x "$_maglev_venv/bin/python" ]]; then
  echo "maglev: no environment in $_maglev_venv yet; run ./dev setup first." >&2
  return 1 2>/dev/null || exit 1
fi

export VIRTUAL_ENV="$_maglev_venv"
case ":$PATH:" in *":$_maglev_venv/bin:"*) ;; *) export PATH="$_maglev_venv/bin:$PATH" ;; esac

_maglev_prepend() {  # _maglev_prepend VAR DIR: put DIR first in VAR once
  local current="${!1:-}"
  case ":$current:" in *":$2:"*) ;; *) export "$1"="$2${current:+:$current}" ;; esac
}
_maglev_prepend AMENT_PREFIX_PATH "$_maglev_venv"
_maglev_prepend CMAKE_PREFIX_PATH "$_maglev_venv"
_maglev_prepend LD_LIBRARY_PATH "$_maglev_venv/lib"
for _maglev_libs in "$_maglev_venv"/lib/python3.11/site-packages/ros_*.libs; do
  [[ -d "$_maglev_libs" ]] && _maglev_prepend LD_LIBRARY_PATH "$_maglev_libs"
done
# The wheels re-execute every Python process once to set LD_LIBRARY_PATH;
# it is set above, so tell them not to.
export _ROS_WHEELS_BOOTSTRAP_COMPLETE=1
export RMW_IMPLEMENTATION="${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}"

if [[ -z "${MAGLEV_ENV_SKIP_WORKSPACE:-}" && -f "$_maglev_root/ros_ws/install/local_setup.bash" ]]; then
  # shellcheck disable=SC1091
  source "$_maglev_root/ros_ws/install/local_setup.bash"
fi
unset _maglev_root _maglev_venv _maglev_libs
unset -f _maglev_prepend
