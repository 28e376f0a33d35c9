"""Trajectories: closed-form values and derivatives checked by finite differences."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from vdcpin import ConfigError, load_robot
from vdcpin.trajectories import (
    NonicMove,
    QuinticMove,
    Sinusoid,
    default_excitation,
    joint_limits,
    paper_trajectory,
    sample_references,
)


def test_paper_trajectory_is_eq_59():
    trajectory = paper_trajectory()
    for t in (0.0, 0.1, 0.37):
        expected = (math.sin(2 * math.pi * t) + 0.088) / (2 * math.pi)
        np.testing.assert_allclose(trajectory(t).q, [expected, expected], rtol=1e-15)
    np.testing.assert_allclose(trajectory(0.0).dq, 1.0)  # d/dt sin(2πt)/(2π) at 0


def test_sinusoid_derivatives_match_finite_differences():
    trajectory = Sinusoid(
        np.array([0.1, -0.2]), np.array([0.5, 0.3]), np.array([0.7, 1.3]), np.array([0.2, 1.0])
    )
    t, h = 0.43, 1e-5
    plus, minus, mid = trajectory(t + h), trajectory(t - h), trajectory(t)
    for value, rate in (("q", "dq"), ("dq", "ddq"), ("ddq", "dddq"), ("dddq", "ddddq")):
        numeric = (getattr(plus, value) - getattr(minus, value)) / (2 * h)
        np.testing.assert_allclose(numeric, getattr(mid, rate), rtol=1e-7)


RATES = (("q", "dq"), ("dq", "ddq"), ("ddq", "dddq"), ("dddq", "ddddq"))


def _assert_derivatives(trajectory, times, *, orders=4, h=1e-5, atol=1e-6):
    """Each derivative up to ``orders`` matches a central difference of the one below.

    At a join, where the next derivative jumps, the central difference is only first-order in
    ``h``: there call with a small ``h`` and a wider ``atol``.
    """
    for t in times:
        plus, minus, mid = trajectory(t + h), trajectory(t - h), trajectory(t)
        for value, rate in RATES[:orders]:
            numeric = (getattr(plus, value) - getattr(minus, value)) / (2 * h)
            scale = max(1.0, np.max(np.abs(getattr(mid, rate))))
            np.testing.assert_allclose(
                numeric, getattr(mid, rate), rtol=1e-6, atol=atol * scale, err_msg=f"{rate} {t}"
            )


JOIN = {"h": 1e-7, "atol": 1e-4}


Q0, Q1 = np.array([0.2, -1.0, 0.0]), np.array([1.0, 0.5, -0.3])


@pytest.mark.parametrize("move", [QuinticMove, NonicMove])
def test_moves_hit_their_ends_at_rest(move):
    trajectory = move(Q0, Q1, t_start=0.5, duration=2.0)
    ends = {0.0: Q0, 0.5: Q0, 2.5: Q1, 4.0: Q1}
    zero = 4 if move is NonicMove else 2  # derivatives that vanish at the ends
    for t, q in ends.items():
        reference = trajectory(t)
        np.testing.assert_allclose(reference.q, q, rtol=0, atol=1e-15)
        for name in ("dq", "ddq", "dddq", "ddddq")[:zero]:
            np.testing.assert_allclose(getattr(reference, name), 0.0, atol=1e-12)
    middle = trajectory(1.5)
    np.testing.assert_allclose(middle.q, (Q0 + Q1) / 2, atol=1e-15)
    peak = (30 / 16 if move is QuinticMove else 630 / 256) * (Q1 - Q0) / 2.0
    np.testing.assert_allclose(middle.dq, peak, rtol=1e-12)


def test_moves_derivatives_match_finite_differences():
    inside, joins = (0.0, 0.51, 0.9, 1.5, 2.3, 2.49, 3.0), (0.5, 2.5)
    for move in (NonicMove(Q0, Q1, 0.5, 2.0), QuinticMove(Q0, Q1, 0.5, 2.0)):
        _assert_derivatives(move, inside)
    _assert_derivatives(NonicMove(Q0, Q1, 0.5, 2.0), joins, **JOIN)
    _assert_derivatives(QuinticMove(Q0, Q1, 0.5, 2.0), joins, orders=2, **JOIN)  # C² only


def test_quintic_jerk_jumps_at_the_ends():
    trajectory = QuinticMove(Q0, Q1, 0.5, 2.0)
    np.testing.assert_allclose(trajectory(0.5 - 1e-9).dddq, 0.0)
    np.testing.assert_allclose(trajectory(0.5 + 1e-9).dddq, 60 * (Q1 - Q0) / 8, rtol=1e-6)


def test_move_errors_name_the_field():
    with pytest.raises(ConfigError, match="'duration'"):
        NonicMove(Q0, Q1, 0.0, 0.0)
    with pytest.raises(ConfigError, match="'q_goal'"):
        QuinticMove(Q0, Q1[:2], 0.0, 1.0)


def test_sinusoid_errors_name_the_field():
    ones = np.ones(2)
    with pytest.raises(ConfigError, match=r"'frequency'.*do not match.*frequency \(3,\)"):
        Sinusoid(0 * ones, ones, np.ones(3), 0 * ones)
    with pytest.raises(ConfigError, match="'phase': entry 1 is nan"):
        Sinusoid(0 * ones, ones, ones, np.array([0.0, np.nan]))
    wave = Sinusoid(0.0, np.ones((2, 3)), np.ones((2, 3)), np.zeros((2, 3)))  # broadcasts
    assert wave(0.25).q.shape == (2, 3)


@pytest.fixture(scope="module", params=["ur5", "panda", "z1", "kinova"])
def excited(request):
    robot = load_robot(request.param)
    excitation = default_excitation(robot)
    times = np.linspace(-1.0, excitation.duration + 1.0, 6001)
    references = [excitation(t) for t in times]
    return robot, excitation, times, references


def test_default_excitation_stays_inside_limits_with_margin(excited):
    robot, _, _, references = excited
    lower, upper = joint_limits(robot.model)
    limited = np.isfinite(upper - lower)
    lower, upper = lower[limited], upper[limited]
    margin = 0.05 * (upper - lower)
    q = np.array([reference.q for reference in references])[:, limited]
    assert np.all(q >= lower + margin) and np.all(q <= upper - margin)
    speed = np.abs([reference.dq for reference in references]).max(axis=0)
    assert np.all(speed <= 0.9 * robot.model.velocityLimit)


def test_default_excitation_starts_and_ends_at_rest_and_moves_every_joint(excited):
    robot, excitation, times, references = excited
    start = excitation(0.0)
    np.testing.assert_array_equal(start.q, excitation.start)
    for name in ("dq", "ddq", "dddq", "ddddq"):
        np.testing.assert_allclose(getattr(start, name), 0.0, atol=1e-12)
        np.testing.assert_allclose(getattr(excitation(excitation.duration), name), 0.0, atol=1e-12)
    q = np.array([reference.q for reference in references])
    np.testing.assert_array_equal(
        q[times <= 0.0], np.broadcast_to(excitation.start, q[times <= 0.0].shape)
    )
    assert np.all(np.ptp(q, axis=0) > 0.1)
    assert excitation.start.shape == (robot.nv,)


def test_default_excitation_start_posture():
    panda = default_excitation(load_robot("panda"))
    lower, upper = joint_limits(load_robot("panda").model)
    np.testing.assert_allclose(panda.start[3], upper[3] - (upper[3] - lower[3]) / 4)  # 0 outside
    np.testing.assert_array_equal(panda.start[[0, 1, 2, 4, 6]], 0.0)  # 0 in the middle half
    kinova = load_robot("kinova")
    _, upper = joint_limits(kinova.model)
    assert np.all(np.isinf(upper[[0, 3, 5]]))  # continuous joints (nq = 2, nv = 1)
    np.testing.assert_array_equal(default_excitation(kinova).start[[0, 3, 5]], 0.0)


def test_default_excitation_derivatives_match_finite_differences():
    excitation = default_excitation(load_robot("ur5"), duration=6.0, ramp=1.5)
    _assert_derivatives(excitation, (-0.5, 0.3, 1.0, 2.2, 3.0, 4.6, 5.5, 6.5))
    _assert_derivatives(excitation, (0.0, 1.5, 4.5, 6.0), **JOIN)  # the window's joins
    short = default_excitation(load_robot("ur5"), duration=1.0, ramp=2.0)  # never fully in
    _assert_derivatives(short, (0.2, 0.5, 0.8))
    _assert_derivatives(short, (0.0, 1.0), **JOIN)


def test_default_excitation_errors_name_the_field():
    robot = load_robot("paper_2dof")
    with pytest.raises(ConfigError, match="'ramp'"):
        default_excitation(robot, duration=2.0, ramp=0.0)
    with pytest.raises(ConfigError, match="'amplitude_fraction'"):
        default_excitation(robot, amplitude_fraction=1.5)
    with pytest.raises(ConfigError, match="'margin'"):
        default_excitation(robot, margin=0.3)
    model = robot.model.copy()
    model.upperPositionLimit[1] = model.lowerPositionLimit[1] - 0.1
    with pytest.raises(ConfigError, match="joint 'joint2'.*'limit': lower limit .* above"):
        default_excitation(dataclasses.replace(robot, model=model))


def test_equal_limits_read_as_no_limits():
    """URDF exporters write lower = upper = 0 for limits never set (example-robot-data's
    double_pendulum): the excitation then swings the joint as if it had none."""
    robot = load_robot("double_pendulum")
    assert np.all(robot.model.lowerPositionLimit == robot.model.upperPositionLimit)
    lower, upper = joint_limits(robot.model)
    assert np.all(lower == -np.inf) and np.all(upper == np.inf)
    excitation = default_excitation(robot, max_half_range=1.0)
    swing = np.array([excitation(t).q for t in np.linspace(0.0, excitation.duration, 401)])
    assert 0.1 < np.abs(swing).max() <= 1.0


def test_sampling_gives_the_references_at_each_instant_row_by_row():
    sinusoid = Sinusoid(
        np.array([0.1, -0.2]), np.array([0.5, 0.3]), np.array([0.7, 1.3]), np.array([0.2, 1.0])
    )
    move = NonicMove(np.array([0.0, 1.0]), np.array([0.5, -1.0]), t_start=0.1, duration=0.3)
    times = np.linspace(0.0, 0.6, 13)
    for trajectory in (sinusoid, move):  # vectorised, and called instant by instant
        batch = sample_references(trajectory, times)
        for name in ("q", "dq", "ddq", "dddq", "ddddq"):
            rows = getattr(batch, name)
            assert rows.shape == (13, 2)
            for t, row in zip(times, rows, strict=True):
                np.testing.assert_allclose(row, getattr(trajectory(t), name), rtol=1e-15, atol=0)


def test_sampled_moves_are_their_closed_forms():
    """The sampled quintic and nonic against their printed polynomials and rates (the
    docstrings' p and p'), before, inside and after the move."""
    times = np.linspace(-0.1, 0.6, 29)
    s = np.clip((times - 0.1) / 0.3, 0.0, 1.0)[:, None]
    delta = np.array([0.5, -2.0])
    closed_forms = {
        QuinticMove: (10 * s**3 - 15 * s**4 + 6 * s**5, 30 * s**2 * (1 - s) ** 2),
        NonicMove: (
            126 * s**5 - 420 * s**6 + 540 * s**7 - 315 * s**8 + 70 * s**9,
            630 * s**4 * (1 - s) ** 4,
        ),
    }
    for cls, (p, dp) in closed_forms.items():
        batch = cls(np.array([0.0, 1.0]), np.array([0.5, -1.0]), t_start=0.1, duration=0.3)
        batch = batch.sample(times)
        np.testing.assert_allclose(batch.q, np.array([0.0, 1.0]) + delta * p, atol=1e-14)
        np.testing.assert_allclose(batch.dq, delta * dp / 0.3, atol=1e-12)


def test_a_sampled_excitation_is_its_window_times_its_sinusoids():
    """q_d = c + w(t) sum_k a_k sin(2 pi f_k t + psi_k), w the nonic of min(t, D - t) / T_r,
    evaluated here term by term."""
    excitation = default_excitation(load_robot("ur5"), duration=6.0, ramp=1.5)
    times = np.linspace(-0.5, 6.5, 71)
    s = np.clip(np.minimum(times, 6.0 - times) / 1.5, 0.0, 1.0)[:, None]
    window = 126 * s**5 - 420 * s**6 + 540 * s**7 - 315 * s**8 + 70 * s**9
    angle = 2 * math.pi * excitation.frequency * times[:, None, None] + excitation.phase
    wave = np.sum(excitation.amplitude * np.sin(angle), axis=2)
    q = excitation.sample(times).q
    np.testing.assert_allclose(q, excitation.start + window * wave, rtol=0, atol=1e-13)
    assert np.abs(q - excitation.start).max() > 0.1
