"""vdcpin's errors survive pickling whole: a study's Dask worker hands them back to the client."""

from __future__ import annotations

import pickle

import pytest

from vdcpin.exceptions import (
    ConfigError,
    PlantStalled,
    RobotModelError,
    RunTimeLimitExceeded,
    SimulationDiverged,
)

ERRORS = [
    ConfigError("must be positive", file="arm.yaml", joint="j2", key="stiffness"),
    RobotModelError("no tip chosen", file="tree.urdf"),
    SimulationDiverged(0.25, "j1", "q", 1e9, signals=object(), reason="beyond its bound"),
    SimulationDiverged(0.5, "j2", "state", None, reason="a block stopped"),
    PlantStalled(0.001, "j2", "step", 1e-15, reason="fastest motor mode 1e-24 s"),
    RunTimeLimitExceeded(60.0, 1.25, 3.0),
]


@pytest.mark.parametrize("error", ERRORS, ids=lambda error: type(error).__name__)
def test_an_error_pickles_to_the_same_class_message_and_fields(error):
    copy = pickle.loads(pickle.dumps(error))
    assert type(copy) is type(error) and str(copy) == str(error)
    fields = set(vars(error)) - {"signals"}
    assert {name: getattr(copy, name) for name in fields} == {
        name: getattr(error, name) for name in fields
    }


def test_a_pickled_divergence_leaves_its_signals_behind():
    copy = pickle.loads(pickle.dumps(ERRORS[2]))
    assert copy.signals is None
