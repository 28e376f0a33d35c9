"""The tables of the docs are renderings of data in the repository, made with today's code."""

import importlib.util
import json
from dataclasses import asdict
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from vdcpin.bandwidth import bandwidth
from vdcpin.result import strict_json
from vdcpin.robot import load_robot
from vdcpin.studies.sweep import SweepSpec

DOCS = Path(__file__).resolve().parents[1] / "docs"


def script(name: str):
    """A script of docs/, imported as a module."""
    spec = importlib.util.spec_from_file_location(name, DOCS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def baselines_table():
    return script("baselines_table")


def test_the_baselines_comparison_is_the_rendering_of_its_data(baselines_table):
    data = json.loads(baselines_table.DATA.read_text())
    assert baselines_table.render(data) in (DOCS / "baselines.md").read_text()


def test_the_baselines_data_were_made_with_the_defaults_of_today(baselines_table):
    """Compare's defaults (noise, periods, hold, ...) and each robot's bandwidth, which sets
    every default gain: a change to either makes the data stale (run docs/baselines_table.py)."""
    data = json.loads(baselines_table.DATA.read_text())
    for hold in baselines_table.HOLDS:
        today = json.loads(strict_json(asdict(baselines_table.settings(hold))))
        assert data["settings"][hold] == today
    for name in baselines_table.ROBOTS:
        assert data["columns"][f"{name} bandwidth"] == bandwidth(load_robot(name))


@pytest.fixture(scope="module")
def studies_tables():
    return script("studies_tables")


def test_the_studys_tables_are_the_rendering_of_its_data(studies_tables):
    assert studies_tables.render(studies_tables.load()) in (DOCS / "studies.md").read_text()


def test_the_studys_data_were_made_with_its_specs_of_today(studies_tables):
    """Each sweep's table was made from the spec in docs/studies/ as it is (its SHA-256 in the
    Parquet metadata), every row of it, once."""
    for sweep, table in studies_tables.load()["sweeps"].items():
        spec = SweepSpec.load(DOCS / "studies" / f"{sweep}.yaml")
        made = pq.read_schema(studies_tables.DATA / f"{sweep}.parquet").metadata
        assert made[b"vdcpin.spec_sha256"].decode() == spec.sha256()
        assert len(table) == len(spec.runs()) and table["key"].is_unique
        assert set(table["spec_sha256"]) == {spec.sha256()}
