# colcon configuration of the maglev workspace; used as
#   cd ros_ws && COLCON_DEFAULTS_FILE=colcon_defaults.yaml colcon build
# (scripts/setup.sh does exactly that).
build:
  base-paths: ["../src"]
