"""Tests of vdcpin.robot_sources: where each robot's URDF and meshes are found."""

from __future__ import annotations

import shutil
from importlib import metadata
from pathlib import Path
from xml.etree import ElementTree

import pytest

import vdcpin
from vdcpin.robot_sources import (
    EXAMPLE_ROBOTS,
    available_robots,
    bundled_robots_dir,
    example_robot_data_share,
    resolve_source,
)

REPO_ROBOTS = Path(__file__).resolve().parents[1] / "robots"

#: The ``<robot name=...>`` of each example-robot-data URDF, read from the files by hand.
URDF_ROBOT_NAMES = {
    "ur3": "ur3",
    "ur5": "ur5",
    "ur10": "ur10",
    "panda": "panda",
    "z1": "z1_description",
    "xarm7": "UF_ROBOT",
    "so101": "so101_new_calib",
    "so100": "so_arm100",
    "talos_left_arm": "talos",
    "kinova": "kinova",
    "double_pendulum": "2dof_planar",
    "double_pendulum_continuous": "2dof_planar",
    "baxter": "baxter",
}

ONE_JOINT_URDF = """<robot name="arm">
  <link name="base"/>
  <link name="l1">
    <inertial><mass value="1"/>
      <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><mesh filename="{mesh}"/></geometry></visual>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
</robot>
"""


def test_bundled_robot_is_the_file_in_robots():
    source = resolve_source("paper_2dof")
    assert source.urdf_path.resolve() == (REPO_ROBOTS / "paper_2dof.urdf").resolve()
    assert bundled_robots_dir().resolve() == REPO_ROBOTS.resolve()
    assert source.name == "paper_2dof"
    assert source.named
    assert source.default_tip is None


def test_example_robot_data_share_is_the_installed_distribution():
    dist = metadata.distribution("example-robot-data")
    expected = Path(str(dist.locate_file("cmeel.prefix/share")))
    assert example_robot_data_share() == expected
    assert (expected / "example-robot-data" / "robots").is_dir()


@pytest.mark.parametrize("name", sorted(EXAMPLE_ROBOTS))
def test_example_robot_resolves_to_its_urdf(name):
    source = resolve_source(name)
    assert source.urdf_path.is_file()
    assert source.urdf_path.suffix == ".urdf"
    assert ElementTree.parse(source.urdf_path).getroot().get("name") == URDF_ROBOT_NAMES[name]
    assert source.name == name
    assert source.named
    # package://example-robot-data/robots/... resolves against the share directory
    assert source.package_dirs == (example_robot_data_share(),)


def test_only_panda_has_a_default_tip():
    tips = {name: resolve_source(name).default_tip for name in EXAMPLE_ROBOTS}
    assert tips.pop("panda") == "panda_hand"
    assert set(tips.values()) == {None}


def test_available_robots_lists_bundled_then_example_robots():
    names = available_robots()
    assert names[0] == "paper_2dof"
    assert names[1:] == sorted(EXAMPLE_ROBOTS)
    assert set(URDF_ROBOT_NAMES) <= set(names)


def test_urdf_path_resolves_to_absolute_file(tmp_path, monkeypatch):
    urdf = tmp_path / "pkg" / "urdf" / "my_arm.urdf"
    urdf.parent.mkdir(parents=True)
    urdf.write_text(ONE_JOINT_URDF.format(mesh="x.stl"))
    monkeypatch.chdir(tmp_path)
    source = resolve_source("pkg/urdf/my_arm.urdf")
    assert source.urdf_path == urdf.resolve()
    assert source.name == "my_arm"
    assert not source.named
    real = urdf.resolve()
    assert source.package_dirs[:3] == (real.parent, real.parent.parent, tmp_path.resolve())
    assert source.package_dirs[-1] == Path(real.anchor)  # every directory above the URDF
    assert resolve_source(Path("pkg/urdf/my_arm.urdf")) == source


def test_urdf_file_named_like_a_robot_is_a_file(tmp_path, monkeypatch):
    shutil.copy(resolve_source("ur5").urdf_path, tmp_path / "ur5.urdf")
    monkeypatch.chdir(tmp_path)
    source = resolve_source("./ur5.urdf")
    assert source.urdf_path == (tmp_path / "ur5.urdf").resolve()
    assert not source.named


def test_missing_urdf_file_names_it(tmp_path):
    missing = tmp_path / "nowhere.urdf"
    with pytest.raises(vdcpin.ConfigError, match="no such URDF file") as info:
        resolve_source(missing)
    assert info.value.file == str(missing)


def test_directory_is_not_a_urdf(tmp_path):
    with pytest.raises(vdcpin.ConfigError, match="no such URDF file"):
        resolve_source(tmp_path)


def test_unknown_name_lists_the_known_ones():
    with pytest.raises(vdcpin.ConfigError) as info:
        resolve_source("ur6")
    message = str(info.value)
    assert message.startswith("unknown robot 'ur6'")
    for name in ("paper_2dof", "ur5", "panda", "baxter"):
        assert name in message
    assert "\n" not in message


def test_package_mesh_of_a_user_urdf_resolves(tmp_path):
    """``package://mypkg/...`` from ``ws/mypkg/urdf/arm.urdf`` is found in ``ws``."""
    meshes = tmp_path / "ws" / "mypkg" / "meshes"
    meshes.mkdir(parents=True)
    ur5_meshes = resolve_source("ur5").urdf_path.parents[1] / "meshes" / "ur5" / "collision"
    shutil.copy(ur5_meshes / "shoulder.stl", meshes / "shoulder.stl")
    urdf = tmp_path / "ws" / "mypkg" / "urdf" / "arm.urdf"
    urdf.parent.mkdir()
    urdf.write_text(ONE_JOINT_URDF.format(mesh="package://mypkg/meshes/shoulder.stl"))
    with pytest.warns(UserWarning, match="no elasticity sidecar"):
        robot = vdcpin.load_robot(urdf)
    paths = [Path(g.meshPath) for g in robot.visual_model.geometryObjects]
    assert paths == [meshes / "shoulder.stl"]
