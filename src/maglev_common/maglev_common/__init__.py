"""Shared ROS plumbing of the maglev nodes: start-up, shutdown and QoS."""
