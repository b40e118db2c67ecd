"""Packaging of maglev_bag (ament_python): executables go to lib/maglev_bag for ros2 run."""

from setuptools import find_packages, setup

PACKAGE = "maglev_bag"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="maglev maintainers",
    maintainer_email="maintainers@maglev.example.org",
    description="rosbag2 (MCAP) bag library and the recorder and player nodes behind ros2 bag.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "recorder = maglev_bag.recorder_node:main",
            "player = maglev_bag.player_node:main",
            "publish_burst = maglev_bag.publish_burst:main",
        ],
    },
)
