"""Packaging of maglev_control (ament_python): executables go to lib/maglev_control for ros2 run."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = "maglev_control"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    package_data={PACKAGE: ["gains/*.yaml"]},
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
    description="Cascade PID levitation and guidance control law (pure library) and the per-control-point PID nodes.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "pid_controller = maglev_control.pid_node:main",
            "pid_container = maglev_control.pid_node:container_main",
        ],
    },
)
