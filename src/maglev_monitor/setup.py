"""Packaging of maglev_monitor (ament_python): executables go to lib/maglev_monitor for ros2 run."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = "maglev_monitor"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    package_data={PACKAGE: ["config/*.yaml", "sweeps/*.yaml", "corpora/*.yaml"]},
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
    description="Rolling DN and CDN by the Hilbert-Huang transform, the monitor node and offline analysis.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "monitor = maglev_monitor.monitor_node:main",
            "sweep = maglev_monitor.sweep:main",
            "analyze = maglev_monitor.analysis:main",
            "calibrate = maglev_monitor.calibrate:main",
            "truth = maglev_monitor.twin_report:main",
        ],
    },
)
