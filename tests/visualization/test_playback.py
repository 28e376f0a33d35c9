"""Tests of the playback scene and its self-contained HTML export."""

from __future__ import annotations

import base64
import re
from pathlib import Path

import numpy as np
import pytest
import umsgpack
from meshcat.servers.zmqserver import VIEWER_ROOT

from vdcpin.exceptions import ConfigError
from vdcpin.result import Result
from vdcpin.visualization import build_scene
from vdcpin.visualization.local_server import local_visualizer

FPS = 30.0  # as in conftest
FRAMES = 31  # 1 s at 30 frames per second, both ends included


def commands(html: str) -> list[bytes]:
    """The msgpack drawing commands of a static export (base64 in ``fetch("data:...")``)."""
    pattern = r'fetch\("data:application/octet-binary;base64,([A-Za-z0-9+/=]*)"\)'
    return [base64.b64decode(data) for data in re.findall(pattern, html)]


def animation_clips(html: str) -> dict[str, dict]:
    """Node path to its animation clip, from the export's one ``set_animation`` command."""
    (command,) = [c for c in commands(html) if b"set_animation" in c]
    animation = umsgpack.unpackb(command)
    assert animation["type"] == "set_animation"
    return {entry["path"]: entry["clip"] for entry in animation["animations"]}


def assert_self_contained(html: str) -> None:
    """No script or stylesheet to fetch; meshcat's viewer script inlined."""
    assert not re.search(r"<script[^>]*\bsrc\s*=", html, re.IGNORECASE)
    assert not re.search(r"<link[^>]*\bhref\s*=\s*[\"']?https?://", html, re.IGNORECASE)
    assert (Path(VIEWER_ROOT) / "main.min.js").read_text(encoding="utf-8") in html


@pytest.fixture(scope="module")
def vis():
    with local_visualizer() as visualizer:
        yield visualizer


def test_paper_2dof_export_is_self_contained_with_both_runs_animated(paper_html):
    html = paper_html.read_text(encoding="utf-8")
    assert_self_contained(html)
    data = commands(html)
    assert any(b"set_animation" in command for command in data)
    clips = animation_clips(html)
    for run in ("vdc-ekf", "ct-pd"):
        for body in ("actual", "desired"):
            for link in ("joint1", "joint2"):
                node = f"/meshcat/runs/{run}/{body}/visuals/{link}_capsule"
                assert any(node.encode() in command for command in data)
                tracks = {track["name"]: track for track in clips[node]["tracks"]}
                assert set(tracks) == {".position", ".quaternion"}
                assert len(tracks[".quaternion"]["keys"]) == FRAMES
                assert clips[node]["fps"] == FPS
        assert f"/meshcat/runs/{run}/tip" in clips
        for node in ("label", "traces/actual", "traces/desired"):
            assert any(f"/meshcat/runs/{run}/{node}".encode() in c for c in data)


def test_capsule_export_poses_follow_the_runs(paper_html):
    clips = animation_clips(paper_html.read_text(encoding="utf-8"))

    def link2_angle(run: str, body: str) -> float:
        """Angle of link 2 about z in the last frame, rad (joint angles add up in the plane)."""
        keys = {
            t["name"]: t["keys"]
            for t in clips[f"/meshcat/runs/{run}/{body}/visuals/joint2_capsule"]["tracks"]
        }
        x, y, z, w = keys[".quaternion"][-1]["value"]
        capsule_axis = np.array([2 * (x * z + w * y), 2 * (y * z - w * x)])  # rotated z, in x-y
        return float(np.arctan2(capsule_axis[1], capsule_axis[0]))

    assert link2_angle("vdc-ekf", "desired") == pytest.approx(1.2)  # q_d = 0.6 rad on each joint
    assert link2_angle("vdc-ekf", "actual") == pytest.approx(0.8 * 1.2)
    assert link2_angle("ct-pd", "actual") == pytest.approx(1.2 * 1.2)


def test_ur5_export_carries_its_meshes_and_a_coloured_ghost(paper_html, ur5_html, ur5):
    html = ur5_html.read_text(encoding="utf-8")
    assert_self_contained(html)
    data = commands(html)
    names = [mesh.name for mesh in ur5.visual_model.geometryObjects]
    clips = animation_clips(html)
    for name in names:
        assert f"/meshcat/runs/vdc/actual/visuals/{name}" in clips
        assert f"/meshcat/runs/vdc/desired/visuals/{name}" in clips
    actual = [c for c in data if b"/meshcat/runs/vdc/actual/visuals/" in c and b"set_object" in c]
    ghost = [c for c in data if b"/meshcat/runs/vdc/desired/visuals/" in c and b"set_object" in c]
    assert len(actual) == len(ghost) == len(names)
    assert all(b"_meshfile_object" in c for c in actual)  # Collada with its own materials
    for command in ghost:  # Collada as geometry, in the translucent ghost material
        material = umsgpack.unpackb(command)["object"]["materials"][0]
        assert material["transparent"] and material["opacity"] == pytest.approx(0.3)
    assert ur5_html.stat().st_size > paper_html.stat().st_size


def test_diverged_tail_is_left_out(vis, paper_2dof, synthetic_run):
    run = synthetic_run(paper_2dof, 1.0)
    run.signals["q"][6:] = np.nan  # diverged after 0.5 s
    build_scene(vis, paper_2dof, {"diverged": run}, fps=FPS)
    clips = animation_clips(vis.static_html())
    track = clips["/meshcat/runs/diverged/actual/visuals/joint1_capsule"]["tracks"][0]
    assert len(track["keys"]) == 16  # 0.5 s at 30 frames per second


def test_a_run_without_q_d_has_no_ghost(vis, paper_2dof, synthetic_run):
    run = synthetic_run(paper_2dof, 1.0)
    del run.signals["q_d"]
    build_scene(vis, paper_2dof, {"alone": run}, fps=FPS)
    clips = animation_clips(vis.static_html())
    assert "/meshcat/runs/alone/actual/visuals/joint1_capsule" in clips
    assert not any("/meshcat/runs/alone/desired" in path for path in clips)


@pytest.mark.parametrize(
    ("signals", "message"),
    [
        ({"t": np.zeros(3)}, "run 'bad' has no signal 'q'"),
        ({"t": np.zeros(3), "q": np.zeros((3, 3))}, r"'q' has shape \(3, 3\), expected \(N, 2\)"),
        ({"t": np.zeros(3), "q": np.zeros((2, 2))}, "differ in length"),
        ({"t": np.zeros(2), "q": np.full((2, 2), np.nan)}, "first sample is not finite"),
        ({"t": np.zeros(2), "q": np.zeros((2, 2))}, "'t' must increase"),
    ],
)
def test_bad_runs_are_config_errors_naming_the_run(vis, paper_2dof, signals, message):
    with pytest.raises(ConfigError, match=message):
        build_scene(vis, paper_2dof, {"bad": Result(signals)})


def test_no_run_or_bad_fps_is_a_config_error(vis, paper_2dof, synthetic_run):
    with pytest.raises(ConfigError, match="no run"):
        build_scene(vis, paper_2dof, {})
    with pytest.raises(ConfigError, match="fps"):
        build_scene(vis, paper_2dof, {"run": synthetic_run(paper_2dof, 1.0)}, fps=0.0)


def test_a_diverged_run_says_so_over_its_robot():
    from vdcpin.visualization.playback import run_label

    t = np.linspace(0.0, 1.0, 5)
    calm = Result({"t": t, "q": np.zeros((5, 2))})
    diverged = Result(
        {"t": t, "q": np.zeros((5, 2))}, info={"diverged": True, "diverged_at": 0.5712}
    )
    assert run_label("vdc-ekf", calm) == "vdc-ekf"
    assert run_label("ct-pd", diverged) == "ct-pd (diverged at 0.571 s)"
