"""vdcpin: Virtual Decomposition Control of flexible-joint robot arms, on top of Pinocchio."""

from .elastic import JointElasticity
from .exceptions import (
    ConfigError,
    DefaultElasticityWarning,
    PlantStalled,
    RobotModelError,
    RunTimeLimitExceeded,
    SimulationDiverged,
    VdcpinError,
    ViewerError,
)
from .plant import FlexibleJointPlant
from .result import Result
from .robot import Robot, load_robot
from .simulation import simulate
from .vdc.controller import VDCController

__all__ = [
    "ConfigError",
    "DefaultElasticityWarning",
    "FlexibleJointPlant",
    "JointElasticity",
    "PlantStalled",
    "Result",
    "Robot",
    "RobotModelError",
    "RunTimeLimitExceeded",
    "SimulationDiverged",
    "VDCController",
    "VdcpinError",
    "ViewerError",
    "load_robot",
    "simulate",
]
