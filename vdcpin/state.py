"""The state a controller sees: what sensors or an observer give about the flexible joints."""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from .exceptions import ConfigError

if TYPE_CHECKING:
    from .trajectories import Reference

#: A controller's input vectors, in the order of the status codes of
#: :func:`vdcpin.vdc.kernels.check_inputs`: the fields of :class:`JointState`, then those of
#: :class:`~vdcpin.trajectories.Reference`.
CONTROLLER_INPUTS = (
    "state.q",
    "state.v",
    "state.phi",
    "state.dphi",
    "state.tau",
    "state.dtau",
    "reference.q",
    "reference.dq",
    "reference.ddq",
    "reference.dddq",
    "reference.ddddq",
)


@dataclass(frozen=True)
class JointState:
    """Link and motor state of a flexible-joint robot, measured or estimated.

    Attributes:
        q: Link configuration, size ``nq`` (rad, m).
        v: Link velocity :math:`\\dot q`, rad/s (m/s).
        phi: Motor position after the gear, rad (m).
        dphi: Motor velocity after the gear, rad/s (m/s).
        tau: Spring torque :math:`\\tau = K(\\phi - q)`, N·m (N).
        dtau: Its rate :math:`\\dot\\tau = K(\\dot\\phi - \\dot q)`, N·m/s (N/s).
    """

    q: np.ndarray
    v: np.ndarray
    phi: np.ndarray
    dphi: np.ndarray
    tau: np.ndarray
    dtau: np.ndarray


def input_error(
    status: int, model: pin.Model, state: JointState, reference: Reference
) -> ConfigError:
    """The error of a nonzero status of :func:`vdcpin.vdc.kernels.check_inputs`, naming the
    input (:data:`CONTROLLER_INPUTS`) and, for a value that is not finite, its joint.

    Args:
        status: The status code.
        model: The controller's model (joint names and configuration indices).
        state: The state checked.
        reference: The reference checked.
    """
    count = len(CONTROLLER_INPUTS)
    field = (abs(status) - 1) % count
    key = CONTROLLER_INPUTS[field]
    block, name = key.split(".")
    value = getattr(state if block == "state" else reference, name)
    if status < 0:
        size = model.nq if field == 0 else model.nv
        return ConfigError(f"has shape {np.shape(value)}, expected ({size},)", key=key)
    index = (status - 1) // count
    return ConfigError(
        f"{value[index]} (entry {index}) is not a finite number",
        joint=joint_of_entry(model, index, configuration=field == 0),
        key=key,
    )


def joint_of_entry(model: pin.Model, index: int, *, configuration: bool = False) -> str:
    """Name of the joint that entry ``index`` of a joint vector belongs to: of a velocity-space
    vector (size ``nv``), or of a configuration (size ``nq``: a continuous joint holds two)."""
    joints = range(1, model.njoints)
    if configuration:
        first = model.idx_qs
        joint = next(j for j in joints if first[j] <= index < first[j] + model.nqs[j])
    else:
        joint = next(j for j in joints if model.idx_vs[j] == index)
    return model.names[joint]


def joint_vector(
    name: str, value: np.ndarray, model: pin.Model, *, configuration: bool = False
) -> np.ndarray:
    """``value`` as a new float vector of the model's size (``nq`` for a configuration, else
    ``nv``), or a :class:`ConfigError` naming ``name`` and, for an entry that is not finite,
    its joint."""
    size = model.nq if configuration else model.nv
    array = np.array(value, dtype=float).reshape(-1)
    if array.size != size:
        raise ConfigError(f"{name} must have {size} entries, got {array.size}", key=name)
    bad = np.flatnonzero(~np.isfinite(array))
    if bad.size:
        joint = joint_of_entry(model, int(bad[0]), configuration=configuration)
        raise ConfigError(f"{name} is not finite: {array[bad[0]]}", joint=joint, key=name)
    return array


def as_vectors(state: JointState, reference: Reference) -> tuple[JointState, Reference]:
    """The state and the reference with every field a C-ordered 1-D float array (converted
    only where needed), as the controllers' compiled checks take them.

    Raises:
        ConfigError: A field is not a vector of numbers (``key`` names it).
    """
    blocks = []
    for block, value in (("state", state), ("reference", reference)):
        converted = {}
        for item in fields(value):
            x = getattr(value, item.name)
            try:
                array = np.ascontiguousarray(x, dtype=float)
            except (TypeError, ValueError):
                array = None
            if array is None or array.ndim != 1:
                raise ConfigError(
                    f"must be a vector of numbers, got {x!r}", key=f"{block}.{item.name}"
                )
            converted[item.name] = array
        blocks.append(replace(value, **converted))
    return blocks[0], blocks[1]
