"""numba's cache of vdcpin's kernels, keyed on content, and the line a compile prints."""

from __future__ import annotations

import importlib.util
import os
import shutil
import subprocess
import sys

import pytest
from numba.core import event

from vdcpin.compilation import cache_by_content, cache_dir

SOURCE = """from numba import njit


@njit(cache=True)
def twice(x):
    return 2 * x


@njit(cache=True)
def four_times(x):
    return twice(twice(x))
"""


def _load(path, name):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture
def sources(tmp_path, monkeypatch):
    """A kernel file, its copy elsewhere with another mtime, and an edited version."""
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "cache"))
    first, copy, edited = (tmp_path / d / "tiny.py" for d in ("a", "b", "c"))
    for path in (first, copy, edited):
        path.parent.mkdir()
    first.write_text(SOURCE)
    shutil.copyfile(first, copy)
    os.utime(copy, (1e9, 1e9))
    edited.write_text(SOURCE.replace("2 * x", "3 * x"))
    for path in (first, copy, edited):
        cache_by_content(path)
    return first, copy, edited


def test_a_copy_elsewhere_loads_the_kernels_an_edit_compiles_them(sources, tmp_path):
    first, copy, edited = (_load(path, f"tiny_{path.parent.name}") for path in sources)
    assert first.four_times(1) == 4
    assert not first.four_times.stats.cache_hits
    assert copy.four_times(1) == 4
    assert copy.four_times.stats.cache_hits and not copy.four_times.stats.cache_misses
    assert edited.four_times(1) == 9
    assert edited.four_times.stats.cache_misses and not edited.four_times.stats.cache_hits
    paths = [m.four_times._cache.cache_path for m in (first, copy, edited)]
    assert paths[0] == paths[1] != paths[2]
    assert paths[0].startswith(str(tmp_path / "cache" / "vdcpin"))


def test_a_compile_says_so_once_a_load_says_nothing(sources, capsys):
    first, copy, _ = sources
    _load(first, "tiny_told").four_times(1)  # compiles four_times and twice
    lines = capsys.readouterr().err.splitlines()
    assert lines == [
        f"vdcpin: compiling the numba kernels of tiny_told (once; cached in {cache_dir()})"
    ]
    _load(copy, "tiny_quiet").four_times(1)
    assert capsys.readouterr().err == ""


def test_the_cache_is_per_user_unless_numba_is_told_where(monkeypatch, tmp_path):
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert cache_dir().parent == tmp_path / "xdg" / "vdcpin"
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "numba"))
    assert cache_dir().parent == tmp_path / "numba" / "vdcpin"


def _run(code: str, env: dict[str, str] | None = None) -> list[str]:
    done = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        timeout=600,
        check=True,
        env=None if env is None else {**os.environ, **env},
    )
    return done.stdout.split()


def test_a_baseline_leaves_the_vdc_tick_uncompiled():
    """A baseline checks its inputs with a kernel of the VDC module, but never runs its tick
    (more than half of vdcpin's compile time): building one must not declare it."""
    code = (
        "import vdcpin\n"
        "from vdcpin.baselines import BASELINE_CLASSES\n"
        "from vdcpin.vdc import kernels\n"
        "robot = vdcpin.load_robot('paper_2dof')\n"
        "for cls in BASELINE_CLASSES.values():\n"
        "    cls(robot, dt=1e-3)\n"
        "print(len(kernels.check_inputs.signatures), len(kernels.fast_tick.signatures))\n"
    )
    assert _run(code) == ["1", "0"]


def test_a_plant_step_compiles_one_version_of_each_stage_kernel(tmp_path):
    """numba compiles a function anew for each constant argument (typed as its literal value):
    the stages of a step share one version. (From an empty cache: a kernel loaded from it
    brings its callees' code, not their signatures.)"""
    code = (
        "import numpy as np, vdcpin\n"
        "from vdcpin import plant_kernels as k\n"
        "from vdcpin.plant import FlexibleJointPlant\n"
        "plant = FlexibleJointPlant(vdcpin.load_robot('paper_2dof'))\n"
        "for _ in range(3):\n"
        "    plant.step(np.ones(2), 1e-3)\n"
        "print(len(k._pair_stage.signatures), len(k.stage_slopes.signatures))\n"
    )
    assert _run(code, {"NUMBA_CACHE_DIR": str(tmp_path)}) == ["1", "1"]


def test_a_compile_of_something_else_passes_quietly(capsys):
    """The notice hears every compile in the process (numba's own, other libraries'): one it
    cannot place must neither raise nor print."""
    cache_by_content(__file__)  # the notice installed
    for data in ({}, {"dispatcher": object()}):
        with event.trigger_event("numba:compile", data=data):
            pass
    assert capsys.readouterr().err == ""
