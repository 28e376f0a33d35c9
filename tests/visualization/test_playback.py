"""Tests of the playback scene and its self-contained HTML export."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from meshcat.servers.zmqserver import VIEWER_ROOT
from replay_reading import (
    ROBOTS,
    animation_clips,
    floats,
    replay_commands,
    robots_object,
    tracks,
)

from vdcpin.exceptions import ConfigError
from vdcpin.result import Result
from vdcpin.visualization import build_scene
from vdcpin.visualization.local_server import local_visualizer

FPS = 30.0  # as in conftest
FRAMES = 31  # 1 s at 30 frames per second, both ends included


def assert_self_contained(html: str) -> None:
    """No script or stylesheet to fetch; meshcat's viewer script inlined."""
    assert not re.search(r"<script[^>]*\bsrc\s*=", html, re.IGNORECASE)
    assert not re.search(r"<link[^>]*\bhref\s*=\s*[\"']?https?://", html, re.IGNORECASE)
    assert (Path(VIEWER_ROOT) / "main.min.js").read_text(encoding="utf-8") in html


@pytest.fixture(scope="module")
def vis():
    with local_visualizer() as visualizer:
        yield visualizer


def copy_tracks(html: str, copy: str) -> dict[int, dict[str, np.ndarray]]:
    """Geometry index to its ``position`` and ``quaternion`` keys in copy ``copy``."""
    result: dict[int, dict[str, np.ndarray]] = {}
    for name, (_, values) in tracks(animation_clips(html)[ROBOTS]).items():
        node, prop = name.split(".")
        owner, _, index = node.rpartition("_")
        if owner == copy:
            result.setdefault(int(index), {})[prop] = values
    return result


def test_paper_2dof_export_is_self_contained_with_both_runs_animated(paper_html):
    html = paper_html.read_text(encoding="utf-8")
    assert_self_contained(html)
    commands = replay_commands(html)
    clips = animation_clips(html)
    robots = tracks(clips[ROBOTS])
    assert clips[ROBOTS]["fps"] == FPS
    for position, run in enumerate(("vdc-ekf", "ct-pd")):
        for part in ("actual", "desired"):
            for index in (0, 1):  # joint1_capsule, joint2_capsule
                for prop in ("position", "quaternion"):
                    times, values = robots[f"run{position}_{part}_{index}.{prop}"]
                    assert np.array_equal(times, np.arange(FRAMES))
                    assert values.shape == (FRAMES, 3 if prop == "position" else 4)
        times, _ = tracks(clips[f"/meshcat/runs/{run}/tip"])[".position"]
        assert len(times) == FRAMES
        for node in ("label", "traces/actual", "traces/desired"):
            assert any(c.get("path") == f"/meshcat/runs/{run}/{node}" for c in commands)
    # The robots come before the animation that moves them (three.js binds a track to what
    # exists when the animation starts).
    kinds = [(c["type"], c.get("path")) for c in commands]
    assert kinds.index(("set_object", ROBOTS)) < kinds.index(("set_animation", ROBOTS))


def test_capsule_export_poses_follow_the_runs(paper_html):
    html = paper_html.read_text(encoding="utf-8")

    def link2_angle(copy: str) -> float:
        """Angle of link 2 about z in the last frame, rad (joint angles add up in the plane)."""
        x, y, z, w = copy_tracks(html, copy)[1]["quaternion"][-1]
        capsule_axis = np.array([2 * (x * z + w * y), 2 * (y * z - w * x)])  # rotated z, in x-y
        return float(np.arctan2(capsule_axis[1], capsule_axis[0]))

    assert link2_angle("run0_desired") == pytest.approx(1.2, abs=1e-6)  # q_d = 0.6 rad each
    assert link2_angle("run0_actual") == pytest.approx(0.8 * 1.2, abs=1e-6)
    assert link2_angle("run1_actual") == pytest.approx(1.2 * 1.2, abs=1e-6)
    # Before the animation plays, each group stands at its first frame (three.js matrices
    # are column-major).
    start = copy_tracks(html, "run1_actual")[1]
    (copy,) = [c for c in robots_object(html)["object"]["children"] if c["name"] == "run1_actual"]
    matrix = np.reshape(copy["children"][1]["matrix"], (4, 4)).T
    assert matrix[:3, 3] == pytest.approx(start["position"][0], abs=1e-6)
    x, y, z, w = start["quaternion"][0].astype(float)
    assert pin.Quaternion(w, x, y, z).matrix() == pytest.approx(matrix[:3, :3], abs=1e-6)
    # The capsule's centre: link 1 (0.5 m) at q1, then half of link 2 (0.5 m) at q1 + q2.
    q = 1.2 * 0.6
    centre = 0.5 * np.array([np.cos(q), np.sin(q)]) + 0.25 * np.array(
        [np.cos(2 * q), np.sin(2 * q)]
    )
    assert copy_tracks(html, "run1_actual")[1]["position"][-1][:2] == pytest.approx(
        centre, abs=1e-6
    )


def test_each_ur5_mesh_is_sent_once_for_the_robot_and_its_ghost(ur5_html, ur5):
    html = ur5_html.read_text(encoding="utf-8")
    assert_self_contained(html)
    scene = robots_object(html)
    geometries = {geometry["uuid"]: geometry for geometry in scene["geometries"]}
    meshes = ur5.visual_model.geometryObjects
    assert len(geometries) == len({mesh.meshPath for mesh in meshes}) == 7
    copies = {copy["name"]: copy for copy in scene["object"]["children"]}
    assert set(copies) == {"run0_actual", "run0_desired"}
    materials = {material["uuid"]: material for material in scene["materials"]}
    for name, copy in copies.items():
        assert [group["name"] for group in copy["children"]] == [
            f"{name}_{index}" for index in range(len(meshes))
        ]
        for index, group in enumerate(copy["children"]):
            (mesh,) = group["children"]
            geometry = geometries[mesh["geometry"]]
            # Pinocchio's own triangles of the mesh, scaled as it loaded them.
            vertices = floats(geometry["data"]["attributes"]["position"]["array"])
            expected = meshes[index].geometry.vertices()
            assert vertices.reshape(-1, 3) == pytest.approx(expected, abs=1e-6)
            material = materials[mesh["material"]]
            if name == "run0_desired":  # the translucent ghost
                assert material["transparent"] and material["opacity"] == pytest.approx(0.3)
            else:
                assert not material["transparent"]
    # The base's colour is the first of its Collada file's materials: 0.5248 grey.
    base_material = materials[copies["run0_actual"]["children"][0]["children"][0]["material"]]
    assert base_material["color"] == 0x868686  # round(255 * 0.5248) = 134


def test_vertex_normals_follow_the_winding_of_an_octahedron():
    """Each vertex of a regular octahedron, faces wound counter-clockwise seen from outside (as
    three.js takes the front), meets four equal faces: its normal is its own direction."""
    from vdcpin.visualization.meshes import vertex_normals

    vertices = np.vstack([np.eye(3), -np.eye(3)])
    faces = []
    for x in (0, 3):
        for y in (1, 4):
            for z in (2, 5):
                a, b, c = vertices[[x, y, z]]
                outward = np.dot(np.cross(b - a, c - a), a + b + c) > 0
                faces.append([x, y, z] if outward else [x, z, y])
    assert vertex_normals(vertices, np.array(faces)) == pytest.approx(vertices)


def test_vertex_normals_of_a_capsule_are_smooth():
    """On Pinocchio's capsule the normals lie along the closed form: from the nearest point
    of the axis segment to the vertex (their sign is the winding's)."""
    from pinocchio.visualize.meshcat_visualizer import createCapsule

    from vdcpin.visualization.meshes import vertex_normals

    length, radius = 0.5, 0.04
    capsule = createCapsule(length, radius)
    vertices = capsule.vertices.astype(float)
    along = np.clip(vertices[:, 2], -length / 2, length / 2)
    exact = vertices - np.column_stack([np.zeros((len(along), 2)), along])
    exact /= np.linalg.norm(exact, axis=1, keepdims=True)
    normals = vertex_normals(vertices, capsule.faces.astype(int))
    assert np.linalg.norm(normals, axis=1) == pytest.approx(1.0)
    angles = np.arccos(np.clip(np.abs(np.sum(normals * exact, axis=1)), 0.0, 1.0))
    assert np.median(angles) < 0.01  # measured 0.0071 rad
    assert angles.max() < 0.05  # measured 0.035 rad, where the caps meet the side


def test_the_kinova_replay_can_be_sent(kinova_html):
    """Three kinova arms over 2 s: 59 MB when each robot carried its own meshes, 3.9 MB with
    each mesh sent once and the keys packed; the issue's budget is 15 MB."""
    assert kinova_html.stat().st_size < 5e6
    clip = animation_clips(kinova_html.read_text(encoding="utf-8"))[ROBOTS]
    times, _ = tracks(clip)["run2_actual_0.position"]
    assert len(times) == 61  # the frame rate, not the 2001 samples


def test_a_diverged_run_holds_its_last_pose(vis, paper_2dof, synthetic_run):
    """Its rows from the first non-finite one on are left out; it then stands still while the
    other runs play on, every clip as long (meshcat loops each clip over its own length)."""
    run = synthetic_run(paper_2dof, 1.0)
    run.signals["q"][6:] = np.nan  # diverged after 0.5 s
    build_scene(vis, paper_2dof, {"diverged": run, "calm": synthetic_run(paper_2dof, 1.0)})
    html = vis.static_html()
    for part in ("actual", "desired"):  # the ghost stops with it
        position = copy_tracks(html, f"run0_{part}")[1]["position"]
        assert len(position) == FRAMES
        assert np.ptp(position[15:], axis=0) == pytest.approx(0.0)  # 0.5 s at 30 per s
        assert np.ptp(position[:16], axis=0).max() > 0.01  # it moved until then
    moving = copy_tracks(html, "run1_actual")[1]["position"]
    assert np.ptp(moving[15:], axis=0).max() > 0.01
    clips = animation_clips(html)
    for name in ("diverged", "calm"):
        times, _ = tracks(clips[f"/meshcat/runs/{name}/tip"])[".position"]
        assert len(times) == FRAMES


def test_a_run_without_q_d_has_no_ghost(vis, paper_2dof, synthetic_run):
    run = synthetic_run(paper_2dof, 1.0)
    del run.signals["q_d"]
    build_scene(vis, paper_2dof, {"alone": run}, fps=FPS)
    html = vis.static_html()
    assert [copy["name"] for copy in robots_object(html)["object"]["children"]] == ["run0_actual"]
    assert set(copy_tracks(html, "run0_actual")) == {0, 1}
    assert copy_tracks(html, "run0_desired") == {}


def test_the_page_shows_the_time_and_a_legend_in_run_order(paper_html):
    html = paper_html.read_text(encoding="utf-8")
    hud = re.search(r"<div id='vdcpin-hud'>(.*?)</div></body>", html, re.DOTALL).group(1)
    assert "<div id='vdcpin-time'>t = 0.00 s</div>" in hud
    assert "left to right: vdc-ekf, ct-pd" in hud
    assert "ghost: the desired motion q_d" in hud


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


def test_each_label_is_square_to_the_camera_and_reads_upright(paper_html):
    commands = replay_commands(paper_html.read_text(encoding="utf-8"))
    (camera,) = [c for c in commands if c["path"] == "/Cameras/default/rotated/<object>"]
    x, z, minus_y = camera["value"]  # meshcat's camera: y up
    towards_camera = np.array([x, -minus_y, z]) / np.linalg.norm([x, minus_y, z])
    labels = [c for c in commands if c["type"] == "set_transform" and c["path"].endswith("label")]
    assert len(labels) == 2
    for label in labels:
        rotation = np.array(label["matrix"]).reshape(4, 4).T[:3, :3]  # column-major
        np.testing.assert_allclose(rotation[:, 2], towards_camera, atol=1e-9)  # not skewed
        assert rotation[2, 0] == pytest.approx(0.0, abs=1e-12) and rotation[2, 1] > 0.5
