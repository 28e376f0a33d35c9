"""vdcpin: Virtual Decomposition Control of flexible-joint robot arms, on top of Pinocchio.

The names below are loaded when first used (PEP 562), so that ``import vdcpin.apps`` (the
command's entry point) does not wait for Pinocchio and numba before Ctrl-C is handled.
"""

from __future__ import annotations

import importlib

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

#: The public names that live in heavier modules, and those modules.
_LAZY = {
    "FlexibleJointPlant": "plant",
    "JointElasticity": "elastic",
    "Result": "result",
    "Robot": "robot",
    "VDCController": "vdc.controller",
    "load_robot": "robot",
    "simulate": "simulation",
}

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


def __getattr__(name: str) -> object:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'vdcpin' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value  # loaded once
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_LAZY})
