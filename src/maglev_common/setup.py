"""Packaging of maglev_common (ament_python): executables go to lib/maglev_common for ros2 run."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = "maglev_common"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    package_data={PACKAGE: []},
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/launch", glob("launch/*.launch.yaml")),
        (f"share/{PACKAGE}/config", glob("config/*.yaml")),
    ],
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="maglev maintainers",
    maintainer_email="maintainers@maglev.example.org",
    description="Shared ROS plumbing of the maglev nodes: start-up, shutdown, QoS, interface checks.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "interface_relay = maglev_common.interface_check:relay_main",
            "heartbeat = maglev_common.heartbeat:main",
            "interface_probe = maglev_common.interface_check:probe_main",
        ],
    },
)
