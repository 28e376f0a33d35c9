"""Closed-loop simulation: plant, sensors, observer and controller wired as separate blocks.

Data flows one way::

    reference ──▶ controller ◀── observer ◀── sensors ◀── plant ◀── u (held over a period)

Per control period :math:`\\Delta t`: the sensors read the plant; the observer (if any) turns
the motor-side measurement into an estimate, else the controller gets the sensors' full state;
the controller computes :math:`u`; the plant integrates ``control_dt / plant_dt`` steps with
:math:`u` held (zero-order hold) and the disturbance :math:`u_d` added.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from typing import Protocol

import numpy as np
import pinocchio as pin

from .exceptions import ConfigError, SimulationDiverged
from .plant import FlexibleJointPlant
from .result import Result
from .robot import Robot
from .sensors import Sensors
from .state import JointState
from .trajectories import Reference


class Controller(Protocol):
    """What :func:`simulate` needs of a controller."""

    dt: float

    def reset(self) -> None:
        """Forget everything learnt during a run."""

    def update(self, t: float, reference: Reference, state: JointState) -> np.ndarray:
        """Motor torques for the coming period, N·m."""


class Observer(Protocol):
    """What :func:`simulate` needs of an observer."""

    def reset(self) -> None:
        """Forget the estimate (the next measurement initialises it)."""

    def update(self, u: np.ndarray | None, y: np.ndarray) -> JointState:
        """Estimate after the torque ``u`` of the last period and the measurement ``y``."""


def _progress(fraction: float, started: float) -> None:
    elapsed = time.perf_counter() - started
    bar = "#" * int(30 * fraction)
    sys.stderr.write(f"\r[{bar:<30}] {100 * fraction:5.1f} % {elapsed:6.1f} s")
    if fraction >= 1.0:
        sys.stderr.write("\n")
    sys.stderr.flush()


def simulate(
    robot: Robot,
    controller: Controller,
    trajectory: Callable[[float], Reference],
    *,
    duration: float,
    control_dt: float | None = None,
    plant_dt: float = 1e-4,
    observer: Observer | None = None,
    noise: Sensors | None = None,
    disturbance: Callable[[float], np.ndarray] | None = None,
    torque_limit: float | np.ndarray | None = None,
    initial_q: np.ndarray | None = None,
    plant: FlexibleJointPlant | None = None,
    progress: bool | None = None,
) -> Result:
    """Run a closed loop and log it.

    Args:
        robot: The robot simulated (the plant's truth).
        controller: Any controller block (``update(t, reference, state) -> u``).
        trajectory: Desired motion, ``trajectory(t) -> Reference``.
        duration: Simulated time, s.
        control_dt: Control period, s; the controller's ``dt`` by default.
        plant_dt: Plant integration step, s (a divisor of ``control_dt``).
        observer: Observer block; without one the controller reads the full state (link
            sensors on).
        noise: Sensors (noise, quantisation); ideal motor encoders by default.
        disturbance: Motor disturbance torque :math:`u_d(t)`, N·m.
        torque_limit: Largest ``|u|``, N·m; the robot's own limit by default.
        initial_q: Initial link configuration (at rest, springs holding gravity); neutral by
            default.
        plant: A plant to use as it is (its state is the initial state); overrides
            ``initial_q``.
        progress: Show a progress bar; by default when stderr is a terminal and the run is long.

    Returns:
        The logs. A run that diverges raises :class:`SimulationDiverged` whose ``signals``
        holds the :class:`Result` up to the divergence.
    """
    control_dt = float(controller.dt if control_dt is None else control_dt)
    substeps = int(round(control_dt / plant_dt))
    if substeps < 1 or abs(substeps * plant_dt - control_dt) > 1e-9 * control_dt:
        raise ConfigError(
            f"plant_dt ({plant_dt} s) must divide control_dt ({control_dt} s)", key="plant_dt"
        )
    model = robot.model
    if plant is None:
        plant = FlexibleJointPlant(robot)
        q0 = pin.neutral(model) if initial_q is None else np.asarray(initial_q, dtype=float)
        g = pin.computeGeneralizedGravity(model, model.createData(), q0)
        plant.reset(q=q0, phi=plant.joint_positions(q0) + g / robot.stiffness)
    sensors = noise if noise is not None else Sensors()
    if observer is None and not sensors.link_sensors:
        sensors = Sensors(
            phi_noise=sensors.phi_noise,
            dphi_noise=sensors.dphi_noise,
            phi_resolution=sensors.phi_resolution,
            link_sensors=True,
            seed=sensors.seed,
        )
    limit = robot.torque_limit if torque_limit is None else np.asarray(torque_limit, float)
    controller.reset()
    if observer is not None:
        observer.reset()
    sensors.reset()
    steps = int(round(duration / control_dt))
    show = progress if progress is not None else (sys.stderr.isatty() and steps > 2000)
    logs: dict[str, list] = {}
    data = model.createData()
    flows = hasattr(controller, "virtual_power_flows")
    started = time.perf_counter()
    u_last = None
    info = {
        "robot": robot.name,
        "controller": type(controller).__name__,
        "observer": type(observer).__name__ if observer is not None else None,
        "control_dt": control_dt,
        "plant_dt": plant_dt,
        "duration": duration,
        "diverged": False,
    }

    def log(name: str, value) -> None:
        logs.setdefault(name, []).append(np.array(value, dtype=float))

    try:
        for k in range(steps):
            t = plant.t
            measurement = sensors.measure(plant)
            if observer is not None:
                state = observer.update(u_last, measurement.y)
            else:
                state = JointState(
                    measurement.q,
                    measurement.v,
                    measurement.phi,
                    measurement.dphi,
                    measurement.tau,
                    measurement.dtau,
                )
            reference = trajectory(t)
            u = np.clip(controller.update(t, reference, state), -limit, limit)
            e = pin.difference(model, plant.q, plant_configuration(plant, reference.q))
            for name, value in (
                ("t", t),
                ("q", plant.q),
                ("q_d", reference.q),
                ("e", e),
                ("v", plant.v),
                ("phi", plant.phi),
                ("dphi", plant.dphi),
                ("tau", plant.tau),
                ("u", u),
            ):
                log(name, value)
            if observer is not None:
                log("q_hat", state.q)
                log("v_hat", state.v)
                log("tau_hat", state.tau)
                log("dtau_hat", state.dtau)
                log("e_hat", pin.difference(model, state.q, plant.q))
            if hasattr(controller, "theta_hat"):
                log("theta_hat", controller.theta_hat)
            if flows:
                a, _ = plant.dynamics(plant.q, plant.v, plant.phi, plant.dphi, u)
                pin.rnea(model, data, plant.q, plant.v, a)
                power = controller.virtual_power_flows(data.f)
                log("p_link", power.link_net)
                log("p_joint", power.joint_net)
            u_d = None if disturbance is None else np.asarray(disturbance(t), dtype=float)
            for _ in range(substeps):
                plant.step(u, plant_dt, u_d)
            u_last = u
            if show and (k + 1) % max(1, steps // 100) == 0:
                _progress((k + 1) / steps, started)
    except SimulationDiverged as error:
        info.update(diverged=True, diverged_at=error.time, divergence=str(error))
        error.signals = Result(_stack(logs), info)
        raise
    info["wall_time"] = time.perf_counter() - started
    return Result(_stack(logs), info)


def plant_configuration(plant: FlexibleJointPlant, theta: np.ndarray) -> np.ndarray:
    """Configuration of joint coordinates ``theta`` (identity without continuous joints)."""
    model = plant.model
    if model.nq == model.nv:
        return np.asarray(theta, dtype=float)
    return pin.integrate(model, pin.neutral(model), theta)


def _stack(logs: dict[str, list]) -> dict[str, np.ndarray]:
    return {name: np.array(values) for name, values in logs.items()}
