"""Packaging of maglev_bringup: launch and parameter files, and the Foxglove bridge node."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = "maglev_bringup"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/launch", glob("launch/*.launch.yaml")),
        (f"share/{PACKAGE}/config", glob("config/*.yaml")),
    ],
    install_requires=["setuptools"],
    zip_safe=False,
    entry_points={"console_scripts": ["foxglove_bridge = maglev_bringup.foxglove_bridge:main"]},
    maintainer="maglev maintainers",
    maintainer_email="maintainers@maglev.example.org",
    description="Launch files and parameter files that bring up the maglev network.",
    license="Apache-2.0",
)
