"""Small serial chains written as URDF files, for tests that need a robot on disk (meshes that
are missing or outside the package, many links)."""

from __future__ import annotations

from pathlib import Path

LINK = """  <link name="link{k}">
    <inertial><origin xyz="0 0 {half}"/><mass value="0.1"/>
      <inertia ixx="1e-4" iyy="1e-4" izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial>{visual}
  </link>
  <joint name="joint{k}" type="revolute">
    <parent link="link{parent}"/><child link="link{k}"/>
    <origin xyz="0 0 {offset}"/><axis xyz="{axis}"/>
    <limit lower="-2" upper="2" effort="10" velocity="5"/>
  </joint>
"""

VISUAL = '\n    <visual><geometry><mesh filename="{mesh}"/></geometry></visual>'


def chain_urdf(path: Path, links: int, *, mesh: str | None = None, length: float = 0.1) -> Path:
    """Write a chain of ``links`` links ``length`` m long (joints about y and z in turn) to
    ``path``; every link draws ``mesh`` (a URDF mesh filename) if given. Returns ``path``."""
    visual = VISUAL.format(mesh=mesh) if mesh else ""
    body = "".join(
        LINK.format(
            k=k,
            parent=k - 1,
            half=length / 2,
            offset=0.0 if k == 1 else length,
            axis="0 1 0" if k % 2 else "0 0 1",
            visual=visual,
        )
        for k in range(1, links + 1)
    )
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(f'<robot name="chain">\n  <link name="link0"/>\n{body}</robot>\n')
    return path
