"""Packaging of maglev_sim (ament_python): executables go to lib/maglev_sim for ros2 run."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = "maglev_sim"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    package_data={PACKAGE: ["vehicles/*.yaml", "scenarios/*.yaml", "guideways/*.yaml", "sweeps/*.yaml"]},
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
    description="EMS maglev vehicle dynamics (pure library), in-process scenario runner, and the simulator node.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "simulator = maglev_sim.simulator_node:main",
            "guideway = maglev_sim.guideway_node:main",
            "run_scenario = maglev_sim.cli:main",
            "stability_check = maglev_sim.stability:main",
            "guideway_sweep = maglev_sim.guideway_sweep:main",
        ],
    },
)
