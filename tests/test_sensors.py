"""Sensors: ideal by default, Gaussian noise and encoder quantisation when asked."""

from __future__ import annotations

import numpy as np
import pytest

import vdcpin
from vdcpin.plant import FlexibleJointPlant
from vdcpin.sensors import Sensors


@pytest.fixture
def plant():
    plant = FlexibleJointPlant(vdcpin.load_robot("paper_2dof"))
    plant.reset(q=np.array([0.3, -0.2]), v=np.array([0.5, 1.0]), phi=np.array([0.31, -0.19]))
    return plant


def test_ideal_motor_encoders_and_no_link_sensors_by_default(plant):
    m = Sensors().measure(plant)
    np.testing.assert_array_equal(m.phi, plant.phi)
    np.testing.assert_array_equal(m.dphi, plant.dphi)
    np.testing.assert_array_equal(m.y, np.concatenate([plant.phi, plant.dphi]))
    for channel in (m.q, m.v, m.tau, m.dtau):
        assert np.all(np.isnan(channel))


def test_link_sensors_report_the_true_link_state(plant):
    m = Sensors(link_sensors=True).measure(plant)
    np.testing.assert_array_equal(m.q, plant.q)
    np.testing.assert_allclose(m.tau, 1e4 * (plant.phi - plant.q))
    np.testing.assert_allclose(m.dtau, 1e4 * (plant.dphi - plant.v))


def test_noise_has_the_requested_standard_deviation(plant):
    sensors = Sensors(phi_noise=1e-3, dphi_noise=[1e-2, 2e-2], seed=3)
    samples = np.array([sensors.measure(plant).y for _ in range(20000)])
    std = samples.std(axis=0)
    np.testing.assert_allclose(std, [1e-3, 1e-3, 1e-2, 2e-2], rtol=0.03)
    np.testing.assert_allclose(samples.mean(axis=0), [*plant.phi, *plant.dphi], atol=3e-4)


def test_quantisation_rounds_to_the_encoder_step(plant):
    step = 2 * np.pi / 4096
    phi = Sensors(phi_resolution=step).measure(plant).phi
    np.testing.assert_allclose(phi / step, np.round(phi / step), atol=1e-9)
    assert np.all(np.abs(phi - plant.phi) <= step / 2 + 1e-15)


def test_reset_replays_the_noise(plant):
    sensors = Sensors(phi_noise=1e-3, seed=5)
    first = sensors.measure(plant).phi
    sensors.reset()
    np.testing.assert_array_equal(sensors.measure(plant).phi, first)


def test_negative_noise_is_a_config_error():
    with pytest.raises(vdcpin.ConfigError, match="phi_noise"):
        Sensors(phi_noise=-1.0)


def test_absent_channels_are_shared_read_only_nan(plant):
    sensors = Sensors()
    first, second = sensors.measure(plant), sensors.measure(plant)
    assert first.q.shape == (2,) and first.v.shape == (2,)
    assert first.q is second.q and first.tau is second.dtau
    with pytest.raises(ValueError):
        first.v[0] = 0.0  # no consumer can turn a missing channel into a reading


def test_compare_and_the_studies_read_real_encoders_by_default(monkeypatch):
    """18 bits per turn, and the velocity noise of a 1 kHz difference of two such readings
    (Δ/(√6 · 1 ms) = 9.8e-3 rad/s, rounded to 0.01): compare's, the objective's and the sweeps'
    defaults, and what a compare run's sensors get."""
    from vdcpin import comparison
    from vdcpin.comparison import ComparisonSettings, compare
    from vdcpin.sensors import ENCODER_RESOLUTION, VELOCITY_NOISE
    from vdcpin.studies.objective import Objective
    from vdcpin.studies.perturbation import Perturbation

    assert ENCODER_RESOLUTION == 2 * np.pi / 2**18
    assert VELOCITY_NOISE == pytest.approx(ENCODER_RESOLUTION / (np.sqrt(6) * 1e-3), rel=0.03)
    for defaults in (ComparisonSettings(), Objective(), Perturbation()):
        assert (defaults.phi_noise, defaults.dphi_noise, defaults.phi_resolution) == (
            0.0,
            VELOCITY_NOISE,
            ENCODER_RESOLUTION,
        )
    seen = []
    simulate = comparison.simulate
    monkeypatch.setattr(
        comparison, "simulate", lambda *a, **k: seen.append(k["noise"]) or simulate(*a, **k)
    )
    robot = vdcpin.load_robot("paper_2dof")
    compare(robot, ComparisonSettings(controllers=("vdc-ekf",), duration=0.01))
    (sensors,) = seen
    assert sensors.phi_resolution == ENCODER_RESOLUTION and sensors.dphi_noise == VELOCITY_NOISE
