"""vdcpin: Virtual Decomposition Control of flexible-joint robot arms, on top of Pinocchio."""

from .elastic import JointElasticity
from .exceptions import ConfigError, RobotModelError, SimulationDiverged, VdcpinError
from .plant import FlexibleJointPlant
from .robot import Robot, load_robot

__all__ = [
    "ConfigError",
    "FlexibleJointPlant",
    "JointElasticity",
    "Robot",
    "RobotModelError",
    "SimulationDiverged",
    "VdcpinError",
    "load_robot",
]
