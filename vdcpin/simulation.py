"""Closed-loop simulation: plant, sensors, observer and controller wired as separate blocks.

Data flows one way::

    reference ──▶ controller ◀── observer ◀── sensors ◀── plant ◀── u (held over a period)

Per control period :math:`\\Delta t`: the sensors read the plant; the observer (if any) turns
the motor-side measurement into an estimate, else the controller gets the sensors' full state;
the controller computes :math:`u`; the plant integrates over the period with :math:`u` held
(zero-order hold) and the disturbance :math:`u_d` added: in the steps its error control
chooses (the default), or in ``control_dt / plant_dt`` fixed RK4 steps.

A tick costs what the blocks cost and little more: the references are sampled ahead
(vectorised for every trajectory of :mod:`vdcpin.trajectories`), every signal is written into
arrays preallocated ahead, and the signals that follow from logged ones (tracking and
estimation errors, net power flows) are computed for many ticks at once: all of the run, or
one block of it at a time when the run is streamed to disk or logs every k-th tick.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Protocol

import numpy as np
import pinocchio as pin
from tqdm.auto import tqdm

from .config_file import positive_time
from .exceptions import ConfigError, RunTimeLimitExceeded, SimulationDiverged
from .metrics import MetricsAccumulator
from .plant import FlexibleJointPlant
from .result import Result, ResultWriter
from .robot import Robot
from .sensors import Sensors
from .starts import Start, initial_state
from .state import JointState
from .trajectories import Reference, Trajectory, sample_references
from .vdc.links import VirtualPowerFlows

#: How the motors may hold a command over its period (:func:`simulate`'s ``hold``).
HOLDS = ("zoh", "extrapolated")


class Controller(Protocol):
    """What :func:`simulate` needs of a controller.

    An adaptive controller also has ``theta_hat`` (its estimates, logged every tick) and may
    have ``copy_theta_hat(out)``, which the log then uses; one with
    ``virtual_power_flows(F)`` has its flows logged when asked (``power_flows=True``); one
    with ``set_torque_limit(limit)`` is told the limits the run applies, before it starts.
    """

    dt: float

    def reset(self) -> None:
        """Forget everything learnt during a run."""

    def update(self, t: float, reference: Reference, state: JointState) -> np.ndarray:
        """Motor torques for the coming period, N·m."""


class Observer(Protocol):
    """What :func:`simulate` needs of an observer."""

    def reset(self, initial: JointState | None = None) -> None:
        """Start afresh from the initial estimate ``initial`` (the start's,
        :mod:`vdcpin.starts`), or from the first measurement when ``None``."""

    def update(self, u: np.ndarray | None, y: np.ndarray) -> JointState:
        """Estimate after the torque ``u`` of the last period and the measurement ``y``."""


def control_ticks(
    duration: float, control_dt: float, plant_dt: float | None, *, least: int = 1
) -> tuple[int, int | None]:
    """The number of control ticks of a run and of plant steps per tick, its times checked.

    Args:
        duration: Simulated time, s.
        control_dt: Control period, s.
        plant_dt: Plant step, s: a divisor of ``control_dt``; ``None`` for the plant's own
            error-controlled steps (the steps per tick are then ``None``).
        least: The fewest ticks the caller can use (the metrics need two).

    Raises:
        ConfigError: A time is not a positive number of seconds, ``plant_dt`` does not divide
            ``control_dt``, or ``duration`` holds fewer than ``least`` control periods
            (``key`` names the field).
    """
    for key, value in (("duration", duration), ("control_dt", control_dt), ("plant_dt", plant_dt)):
        if value is not None or key != "plant_dt":
            positive_time(value, key)
    substeps = None if plant_dt is None else round(control_dt / plant_dt)
    if substeps is not None and (
        substeps < 1 or abs(substeps * plant_dt - control_dt) > 1e-9 * control_dt
    ):
        raise ConfigError(
            f"plant_dt ({plant_dt} s) must divide control_dt ({control_dt} s)", key="plant_dt"
        )
    steps = round(duration / control_dt)
    if steps < least:
        raise ConfigError(
            f"{duration} s holds {steps} control periods of {control_dt} s; at least {least} "
            "needed",
            key="duration",
        )
    return steps, substeps


def _torque_limit(robot: Robot, torque_limit: float | np.ndarray | None) -> np.ndarray:
    """The run's largest ``|u|`` per joint, N·m (N): the robot's, or ``torque_limit`` checked.

    The robot's limit (its sidecar's ``torque_limit``) is what its drives can deliver: a run
    may ask for less, never more, so that the one limit the run clips to, tells the
    controller and logs is what the motors give (the plant's own clip at the robot's limit
    never binds).
    """
    own = np.broadcast_to(robot.torque_limit, (robot.nv,))
    if torque_limit is None:
        return own
    try:
        limit = np.broadcast_to(np.asarray(torque_limit, dtype=float), (robot.nv,))
    except ValueError:
        raise ConfigError(
            f"must be a number or {robot.nv} numbers, got {torque_limit!r}", key="torque_limit"
        ) from None
    bad = np.flatnonzero(~(limit > 0.0))  # NaN too; inf is no limit
    if bad.size:
        raise ConfigError(
            f"must be positive, got {limit[bad[0]]}",
            joint=robot.joint_names[bad[0]],
            key="torque_limit",
        )
    above = np.flatnonzero(limit > own)
    if above.size:
        i = above[0]
        raise ConfigError(
            f"{limit[i]:g} N·m is above the {own[i]:g} N·m the robot's drives deliver (its "
            "sidecar's torque_limit): ask for at most that, or raise it in the sidecar",
            joint=robot.joint_names[i],
            key="torque_limit",
        )
    return limit


def simulate(
    robot: Robot,
    controller: Controller,
    trajectory: Trajectory,
    *,
    duration: float,
    control_dt: float | None = None,
    plant_dt: float | None = None,
    observer: Observer | None = None,
    noise: Sensors | None = None,
    disturbance: Callable[[float], np.ndarray] | None = None,
    torque_limit: float | np.ndarray | None = None,
    initial_q: np.ndarray | None = None,
    start: str | Start = "rest",
    plant: FlexibleJointPlant | None = None,
    stream: str | Path | None = None,
    block: int = 10_000,
    log_every: int = 1,
    band: float = 1.15e-3,
    after: float | None = None,
    power_flows: bool = False,
    motor_faults: tuple = (),
    hold: str = "zoh",
    progress: bool | None = None,
    wall_time_limit: float | None = None,
) -> Result:
    """Run a closed loop and log it.

    Args:
        robot: The robot simulated (the plant's truth).
        controller: Any controller block (``update(t, reference, state) -> u``).
        trajectory: Desired motion, ``trajectory(t) -> Reference``.
        duration: Simulated time, s.
        control_dt: Control period, s; the controller's ``dt`` by default.
        plant_dt: Plant integration step, s (a divisor of ``control_dt``), fixed-step RK4
            (:meth:`FlexibleJointPlant.step`); by default the plant chooses its steps in
            each control period to its error tolerance
            (:meth:`FlexibleJointPlant.advance`).
        observer: Observer block; without one the controller reads the full state (link
            sensors on).
        noise: Sensors (noise, quantisation); ideal motor encoders by default.
        disturbance: Motor disturbance torque :math:`u_d(t)`, N·m.
        torque_limit: Largest ``|u|``, N·m (one number or one per joint), at most the robot's
            own limit, which is the default; ``u`` is clipped to it before it is logged and
            the controller is told it (``set_torque_limit``).
        initial_q: Initial link configuration :math:`q_0` of the ``rest`` and ``paper``
            starts; neutral by default.
        start: How the plant and the observer start (:mod:`vdcpin.starts`): ``"rest"`` (at
            rest at ``initial_q``, springs holding gravity; the observer from its first
            measurement), ``"paper"`` (at ``initial_q`` moving at :math:`\\dot q_d(0)`; the
            observer told the state on the trajectory), ``"on-trajectory"`` (plant and
            observer on the trajectory), or a :class:`vdcpin.starts.Start`.
        plant: A plant to use (another robot than ``robot``, or other settings): with the
            ``"rest"`` start its state is the initial state (``initial_q`` unused); the
            other starts set it.
        stream: A directory to write the log to as the run goes, ``block`` ticks at a time
            (:class:`vdcpin.result.ResultWriter`): memory then holds one block whatever the
            run's length, and the :class:`Result` returned (or carried by a
            :class:`SimulationDiverged`) is memory-mapped from those files
            (:meth:`Result.load_stream`). The directory is started afresh (an earlier
            stream there removed), and readable up to the last block written if the run is
            interrupted (a ``KeyboardInterrupt`` writes the rows of the block under way
            first) or killed.
        block: Ticks per block written when streaming (or kept, with ``log_every``).
        log_every: Log every k-th tick only (the first, the (k+1)-th, ...). The metrics are
            still computed on every tick, as the run goes, into ``info["metrics"]``, with
            ``band`` and ``after`` (:func:`vdcpin.metrics.compute_metrics`, which returns them
            for this run when asked with the same).
        band: Settling band of those metrics, rad.
        after: Start of their after-transient window, s (by default as for
            :func:`vdcpin.metrics.compute_metrics`).
        power_flows: Log the virtual power flows of a controller that has them (``p_link``,
            ``p_joint``): an RNEA of the plant's motion and the flows at every tick, about as
            much again as a VDC tick; off by default.
        motor_faults: Faults of the motors (:class:`vdcpin.faults.MotorFault`), applied in
            order to the torque after the drive's limit; ``u`` logs the commanded torque
            (what the controller and the observer know), ``u_applied`` what the motors gave.
        hold: How the motors hold each command over its period: ``"zoh"`` (default, the
            paper's), or ``"extrapolated"``, the command extrapolated to the middle of the
            period, :math:`u = \\tfrac32 u_k - \\tfrac12 u_{k-1}`, which takes out the
            half-period delay of a zero-order hold (Åström & Wittenmark, *Computer-Controlled
            Systems*, 3rd ed., 1997, sec. 8.2); ``u`` logs what the motors were given.
        progress: Show a progress bar; by default when stderr is a terminal and the run is long.
        wall_time_limit: Largest wall time the run may take, s (checked every tick);
            unbounded by default.

    Returns:
        The logs. A run that diverges raises :class:`SimulationDiverged` whose ``signals``
        holds the :class:`Result` up to the divergence.

    Raises:
        RunTimeLimitExceeded: The run took longer than ``wall_time_limit``.
    """
    control_dt = float(controller.dt if control_dt is None else control_dt)
    steps, substeps = control_ticks(duration, control_dt, plant_dt)
    if not int(block) >= 1:
        raise ConfigError(f"must be at least one tick, got {block}", key="block")
    if not int(log_every) >= 1:
        raise ConfigError(f"must be at least 1 (every tick), got {log_every}", key="log_every")
    if hold not in HOLDS:
        raise ConfigError(f"must be one of {', '.join(HOLDS)}, got {hold!r}", key="hold")
    if wall_time_limit is not None and not wall_time_limit > 0:
        raise ConfigError(f"must be > 0 s, got {wall_time_limit!r}", key="wall_time_limit")
    model = robot.model
    keep = plant is not None and isinstance(start, str) and start == "rest"  # its own state
    plant = plant if plant is not None else FlexibleJointPlant(robot)
    sensors = noise if noise is not None else Sensors()
    if observer is None and not sensors.link_sensors:
        sensors = sensors.with_link_sensors()
    _check_fault_joints((*sensors.faults, *motor_faults), robot.joint_names)
    limit = _torque_limit(robot, torque_limit)
    set_limit = getattr(controller, "set_torque_limit", None)
    if set_limit is not None:  # the controller knows what the drives deliver
        set_limit(limit)
    # every signal preallocated for the run, or for a block of it (streamed, or decimated)
    rows = steps if stream is None and log_every == 1 else min(steps, int(block))
    schedule = _Clock(trajectory, plant.t, control_dt, steps, rows, list(model.names)[1:])
    times, references = schedule.block(0)  # sampled up front, a block at a time
    first = Reference.of(*(column[0] for column in schedule.fields(references)))
    initial = None if keep else initial_state(robot, start, first, initial_q)
    controller.reset()
    if observer is not None:
        observer.reset(None if initial is None else initial.estimate)
    sensors.reset()
    show = progress if progress is not None else (sys.stderr.isatty() and steps > 2000)
    every = max(1, steps // 100) if show else steps + 1  # ticks between progress updates
    bar = tqdm(total=steps, unit="tick", disable=not show, leave=False)
    nq, nv = model.nq, model.nv
    sizes = {"q": nq, "u": nv}
    if motor_faults:
        sizes["u_applied"] = nv
    if observer is not None:
        sizes.update(q_hat=nq, v_hat=nv, tau_hat=nv, dtau_hat=nv)
    adaptive = hasattr(controller, "theta_hat")
    copy_theta = getattr(controller, "copy_theta_hat", None) if adaptive else None
    flows = power_flows and hasattr(controller, "virtual_power_flows")
    if flows:
        sizes.update(p_parent=nv, p_link_side=nv)  # one link per joint
    info = {
        "robot": robot.name,
        "controller": type(controller).__name__,
        "observer": type(observer).__name__ if observer is not None else None,
        "control_dt": control_dt,
        "plant_dt": plant_dt,
        "duration": duration,
        "hold": hold,
        # N·m, None where unlimited: the info as JSON will hold it (JSON has no inf)
        "torque_limit": [x if math.isfinite(x) else None for x in limit.tolist()],
        "diverged": False,
    }
    sink = None  # where full blocks go: a file writer, or the decimated log in memory
    if stream is not None or log_every > 1:
        totals = None  # the full log (streamed) holds every tick: no metrics as it goes
        if log_every > 1:
            totals = MetricsAccumulator(nv, steps, steps * control_dt, band=band, after=after)
        writer = ResultWriter(stream, info) if stream is not None else None
        sink = _Sink(writer, int(log_every), totals)
    logs = {name: np.empty((rows, size)) for name, size in sizes.items()}
    logs["state"] = np.empty((rows, 4, nv))  # the plant's v, phi, dphi, tau, in one copy
    if adaptive:
        logs["theta_hat"] = np.empty((rows, *np.shape(controller.theta_hat)))
    q_log, state_log, u_log = logs["q"], logs["state"], logs["u"]
    applied_log = logs.get("u_applied")
    theta_log = logs.get("theta_hat")
    if observer is not None:
        q_hat_log, v_hat_log, tau_hat_log, dtau_hat_log = (
            logs[name] for name in ("q_hat", "v_hat", "tau_hat", "dtau_hat")
        )
    if flows:
        parent_log, link_side_log = logs["p_parent"], logs["p_link_side"]
        wrenches = np.empty((nv, 6))
        data = model.createData()
        # the joint wrenches in data, as references that each RNEA call updates in place
        forces = [data.f[j] for j in range(1, model.njoints)]
    parents = None  # of the links in the power flows, known after the first tick
    lower, upper = -limit, limit
    q_d, dq_d, ddq_d, ddd_q, dddd_q = schedule.fields(references)
    instants = times.tolist()  # Python floats: cheaper to hand out than NumPy scalars
    started = time.perf_counter()
    deadline = math.inf if wall_time_limit is None else started + wall_time_limit
    u_last = None
    previous = None if hold == "zoh" else np.empty(robot.nv)  # the last command, extrapolated
    plant_steps = 0  # the adaptive plant's, over the run
    logged = 0  # ticks whose rows are complete
    base = 0  # the first tick of the block in memory
    clock = time.perf_counter
    spent_observer = spent_controller = spent_plant = 0.0  # s, the blocks' own time
    y = np.empty(2 * nv)  # the motor encoders' readings, rewritten every tick
    limited = bool(np.isfinite(limit).any())
    try:
        if initial is not None:  # a state the plant cannot hold diverges at t = 0
            x = initial.plant
            plant.reset(q=x.q, v=x.v, phi=x.phi, dphi=x.dphi, t=float(times[0]))
        for k in range(steps):
            r = k - base  # the row of the block in memory
            t = instants[r]
            if observer is not None:
                sensors.read_motors(plant, y)
                start = clock()
                state = observer.update(u_last, y)
                spent_observer += clock() - start
            else:
                m = sensors.measure(plant)
                state = JointState(m.q, m.v, m.phi, m.dphi, m.tau, m.dtau)
            reference = Reference.of(q_d[r], dq_d[r], ddq_d[r], ddd_q[r], dddd_q[r])
            start = clock()
            command = controller.update(t, reference, state)
            spent_controller += clock() - start
            if previous is not None:
                held = 1.5 * command - 0.5 * previous if k else command
                previous[:] = command
                command = held
            u = u_log[r]  # a row the log keeps: u stays valid as u_last for the observer
            if limited:  # two ufuncs: np.clip with out= costs five times as much
                np.maximum(command, lower, out=u)
                np.minimum(u, upper, out=u)
            else:
                u[:] = command
            plant.copy_state(q_log[r], state_log[r])
            if observer is not None:
                q_hat_log[r], v_hat_log[r] = state.q, state.v
                tau_hat_log[r], dtau_hat_log[r] = state.tau, state.dtau
            if copy_theta is not None:
                copy_theta(theta_log[r])
            elif adaptive:
                theta_log[r] = controller.theta_hat
            if flows:
                # the actual joint wrenches: RNEA at the plant's motion (ABA's acceleration)
                pin.rnea(model, data, q_log[r], state_log[r, 0], plant.link_acceleration())
                for j, force in enumerate(forces):
                    wrenches[j] = force.np
                power = controller.virtual_power_flows(wrenches)
                parent_log[r], link_side_log[r] = power.parent_side, power.link_side
                parents = power.parents
            logged = k + 1
            u_d = None if disturbance is None else np.asarray(disturbance(t), dtype=float)
            delivered = u
            if applied_log is not None:
                delivered = applied_log[r]
                delivered[:] = u
                for fault in motor_faults:
                    fault.spoil(t, delivered)
            start = clock()
            if substeps is None:  # u held over the period
                plant_steps += plant.advance(delivered, control_dt, u_d)
            else:
                plant.step(delivered, plant_dt, u_d, steps=substeps)
            now = clock()
            spent_plant += now - start
            if now > deadline:  # the plant's own clock reading: the check costs nothing
                raise RunTimeLimitExceeded(wall_time_limit, plant.t, duration)
            u_last = u
            if sink is not None and r == rows - 1:  # a full block: out of memory
                sink.append(_signals(model, times, references, logs, rows, parents), base)
                base += rows
                if base < steps:
                    times, references = schedule.block(base)
                    q_d, dq_d, ddq_d, ddd_q, dddd_q = schedule.fields(references)
                    instants = times.tolist()
            if (k + 1) % every == 0:
                bar.update(every)
    except ConfigError as error:
        if logged == 0:  # at the first tick: the blocks do not fit the run (a set-up error)
            raise
        # later, a block gave up on what the run fed it (a diverged filter, a NaN torque)
        diverged = SimulationDiverged(
            plant.t,
            error.joint or robot.joint_names[0],
            error.key or "state",
            None,
            reason=f"a block stopped on what the run fed it: {error}",
        )
        info.update(diverged=True, diverged_at=diverged.time, divergence=str(diverged))
        diverged.signals = _finish(
            model, times, references, logs, logged, parents, base, sink, info
        )
        raise diverged from error
    except SimulationDiverged as error:
        info.update(diverged=True, diverged_at=error.time, divergence=str(error))
        error.signals = _finish(model, times, references, logs, logged, parents, base, sink, info)
        raise
    except KeyboardInterrupt:  # a stream keeps the rows of the block under way (incomplete)
        if sink is not None and sink.writer is not None and logged > base:
            # the rows of the block in memory, in their place (whether or not the writing of
            # a full block was under way)
            sink.append(_signals(model, times, references, logs, logged - base, parents), base)
        raise
    finally:
        bar.close()
    info["block_time"] = {
        "plant": spent_plant,
        "observer": spent_observer,
        "controller": spent_controller,
    }
    info["wall_time"] = time.perf_counter() - started
    info["plant_steps"] = plant_steps if substeps is None else substeps * steps
    return _finish(model, times, references, logs, logged, parents, base, sink, info)


def _check_fault_joints(faults: tuple, joints: list[str]) -> None:
    """Every fault that names a joint by index names one of the robot's."""
    for fault in faults:
        joint = getattr(fault, "joint", None)
        if joint is not None and not 0 <= int(joint) < len(joints):
            raise ConfigError(
                f"{type(fault).__name__}: joint index {joint} is not in 0..{len(joints) - 1}",
                key="joint",
            )


class _Clock:
    """The loop's clock: the controller's sampling instants and their references, sampled a
    block of ``rows`` ticks at a time (the whole run, unless it is streamed)."""

    def __init__(self, trajectory, start, period, steps, rows, joints) -> None:
        self.trajectory, self.start, self.period = trajectory, start, period
        self.steps, self.rows, self.joints = steps, rows, joints

    def block(self, first: int) -> tuple[np.ndarray, Reference]:
        """The instants of ticks ``first ..`` (``rows`` of them, or up to the run's end), s,
        and their references, checked."""
        ticks = np.arange(first, min(first + self.rows, self.steps))
        times = self.start + self.period * ticks
        references = sample_references(self.trajectory, times)
        _check_references(references, times, self.joints)
        return times, references

    @staticmethod
    def fields(references: Reference) -> tuple[np.ndarray, ...]:
        """``q, dq, ddq, dddq, ddddq`` of sampled references, rows per tick."""
        return (references.q, references.dq, references.ddq, references.dddq, references.ddddq)


def _check_references(references: Reference, times: np.ndarray, joints: list[str]) -> None:
    """Once per block: every field of the sampled references is finite, one column per
    joint."""
    for name in ("q", "dq", "ddq", "dddq", "ddddq"):
        value = np.asarray(getattr(references, name))
        if value.shape != (times.size, len(joints)):
            raise ConfigError(
                f"the trajectory gives {name} of shape {value.shape[1:]} per instant; "
                f"the robot needs ({len(joints)},)",
                key=name,
            )
        bad = np.argwhere(~np.isfinite(value))
        if bad.size:
            tick, column = bad[0]
            raise ConfigError(
                f"the trajectory gives {name} = {value[tick, column]} at t = {times[tick]:g} s",
                joint=joints[column],
                key=name,
            )


def _finish(
    model: pin.Model,
    times: np.ndarray,
    references: Reference,
    logs: dict[str, np.ndarray],
    logged: int,
    parents: np.ndarray | None,
    base: int,
    sink: _Sink | None,
    info: dict,
) -> Result:
    """The run's :class:`Result`: from the logs in memory, or the last block handed to the
    ``sink`` and its result."""
    if sink is None:
        return Result(_signals(model, times, references, logs, logged, parents), info)
    if logged > base or base == 0:  # the last rows (or an empty run's signals)
        sink.append(_signals(model, times, references, logs, logged - base, parents), base)
    return sink.close(info)


class _Sink:
    """Where a run's blocks of ticks go when it is streamed or logs every k-th tick: the
    metrics take every tick, the log (a file ``writer``, or memory) every ``every``-th."""

    def __init__(
        self, writer: ResultWriter | None, every: int, totals: MetricsAccumulator | None
    ) -> None:
        self.writer, self.every, self.totals = writer, every, totals
        self.kept: list[dict[str, np.ndarray]] = []

    def append(self, signals: dict[str, np.ndarray], first: int) -> None:
        """A block of ticks ``first ..``, every signal at every tick."""
        t = signals["t"]
        if self.totals is not None and len(t):
            dt = np.full(len(t), self.totals.duration / self.totals.ticks)
            self.totals.add(t, dt, signals["e"], signals["u"], signals["dphi"])
        offset = -first % self.every  # the ticks logged are the multiples of every
        kept = {name: value[offset :: self.every] for name, value in signals.items()}
        if self.writer is not None:  # at the row of tick first: a block written again stays one
            self.writer.append(kept, at=-(-first // self.every))
        else:
            self.kept.append({name: value.copy() for name, value in kept.items()})

    def close(self, info: dict) -> Result:
        """The run: the files opened, or the kept rows joined; with a log of every k-th tick
        the metrics of every tick in ``info["metrics"]``."""
        if self.totals is not None and not info["diverged"]:
            info["metrics"] = {**self.totals.metrics().to_dict(), "log_every": self.every}
        info["log_every"] = self.every
        if self.writer is not None:
            return self.writer.close(info)
        names = self.kept[0]
        return Result({n: np.concatenate([b[n] for b in self.kept]) for n in names}, info)


def _signals(
    model: pin.Model,
    times: np.ndarray,
    references: Reference,
    logs: dict[str, np.ndarray],
    ticks: int,
    parents: np.ndarray | None,
) -> dict[str, np.ndarray]:
    """The first ``ticks`` rows of the logs (and of the block's ``times`` and
    ``references``), with the signals derived from them for all these ticks at once: the
    tracking error ``e``, the estimation error ``e_hat`` and the net power flows."""
    q = logs["q"][:ticks]
    q_d = references.q[:ticks]  # (ticks, nv): _check_references saw to it
    e = _differences(model, q, _configurations(model, q_d))
    signals = {"t": times[:ticks], "q": q, "q_d": q_d, "e": e}
    for row, name in enumerate(("v", "phi", "dphi", "tau")):
        signals[name] = np.ascontiguousarray(logs["state"][:ticks, row])
    signals["u"] = logs["u"][:ticks]
    if "u_applied" in logs:
        signals["u_applied"] = logs["u_applied"][:ticks]
    if "q_hat" in logs:
        for name in ("q_hat", "v_hat", "tau_hat", "dtau_hat"):
            signals[name] = logs[name][:ticks]
        signals["e_hat"] = _differences(model, signals["q_hat"], q)
    if "theta_hat" in logs:
        signals["theta_hat"] = logs["theta_hat"][:ticks]
    if "p_parent" in logs:
        # VirtualPowerFlows with time along the last axis: its per-link arithmetic, every tick
        flows = VirtualPowerFlows(
            parent_side=logs["p_parent"][:ticks].T,
            link_side=logs["p_link_side"][:ticks].T,
            parents=np.full(model.nv, -1) if parents is None else parents,  # no tick: empty
        )
        signals["p_link"] = np.ascontiguousarray(flows.link_net.T)
        signals["p_joint"] = np.ascontiguousarray(flows.joint_net.T)
    return signals


def _configurations(model: pin.Model, theta: np.ndarray) -> np.ndarray:
    """Configurations of the rows of joint coordinates ``theta`` (rad, m), shape (N, nq)."""
    if model.nq == model.nv:  # revolute and prismatic joints only: q is theta
        return theta
    neutral = pin.neutral(model)
    return np.array([pin.integrate(model, neutral, row) for row in theta]).reshape(-1, model.nq)


def _differences(model: pin.Model, q0: np.ndarray, q1: np.ndarray) -> np.ndarray:
    """Rows of ``pinocchio.difference(model, q0[k], q1[k])``, rad (m), shape (N, nv)."""
    if model.nq == model.nv:  # vector-space joints: Pinocchio's difference is q1 - q0
        return q1 - q0
    return np.array([pin.difference(model, a, b) for a, b in zip(q0, q1, strict=True)]).reshape(
        -1, model.nv
    )
