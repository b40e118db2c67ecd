"""A ``ros2`` command for workspaces built on the ROS 2 PyPI wheels.

ros2cli, launch and rosbag2 are not published as wheels, so this package
provides the verbs maglev users need with ros2cli's syntax and output shape.
When a real ros2cli is on PATH (a sourced ROS 2 distro) it is used instead.
"""
