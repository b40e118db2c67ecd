"""maglev_sim: vehicle, magnet, coil and track physics of EMS maglev vehicles (pure, no ROS).

Main entry points: :func:`load_vehicle`, :class:`Simulation` (sample /
advance per control period), :func:`load_scenario` and :func:`run`.
"""

from maglev_common.blas import hold_blas_to_one_thread
from maglev_common.validation import ConfigError

from .scenario import Scenario, load_scenario
from .simulation import ControlPointLayout, Event, SensorFrame, Simulation, SimulationSettings
from .vehicle import VehicleModel, load_vehicle

hold_blas_to_one_thread()  # the same bits in every process (see maglev_common.blas)

__all__ = [
    "ConfigError",
    "ControlPointLayout",
    "Event",
    "Scenario",
    "SensorFrame",
    "Simulation",
    "SimulationSettings",
    "VehicleModel",
    "load_scenario",
    "load_vehicle",
]
