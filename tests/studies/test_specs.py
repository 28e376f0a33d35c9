"""The robustness study's specs are installed with vdcpin (``vdcpin.studies.specs``)."""

from __future__ import annotations

import importlib.resources
from pathlib import Path

import yaml

DOCS = Path(__file__).parents[2] / "docs" / "studies"


def test_the_studys_specs_are_a_package_resource_equal_to_docs_studies():
    specs = importlib.resources.files("vdcpin.studies.specs")
    names = sorted(path.name for path in DOCS.glob("*.yaml"))
    assert names == [
        "robustness.yaml",
        "robustness_default.yaml",
        "robustness_full_state.yaml",
        "robustness_tuned_full_state.yaml",
    ]
    for name in names:
        text = (specs / name).read_text()
        assert text == (DOCS / name).read_text()
        assert {"robots", "controllers", "cases"} <= set(yaml.safe_load(text))
