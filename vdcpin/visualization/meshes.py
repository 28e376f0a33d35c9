"""Every robot of a replay in one meshcat object, each mesh's triangles sent once.

meshcat loads each ``set_object`` command on its own: drawn node by node, the six robots of
a three-run replay (each run's robot and its ghost) send every mesh six times, 59 MB for
three kinova arms. Within one command three.js's JSON lets objects share a geometry, so here
each mesh goes once, as packed arrays (float32 positions and normals, 16-bit indices where
they fit: a third of the Collada text), and every copy of the robot refers to it.

Each geometry of each copy is a group named :meth:`RobotCopies.node`, the mesh inside it:
an animation moves the group (:class:`Keyframes`), the mesh keeps its fixed scale.
"""

from __future__ import annotations

import warnings
import xml.etree.ElementTree as ElementTree
from dataclasses import dataclass
from pathlib import PurePath

import coal
import meshcat.geometry as mg
import numpy as np
import pinocchio as pin
import umsgpack
from pinocchio.visualize import MeshcatVisualizer
from pinocchio.visualize.meshcat_visualizer import loadMesh

FLOAT32 = 0x17
"""msgpack extension code meshcat's viewer reads as a ``Float32Array``."""

INDEX_TYPES = {np.uint16: ("Uint16Array", 0x14), np.uint32: ("Uint32Array", 0x16)}
"""three.js typed-array name and msgpack extension code of each index type."""


def packed(array: np.ndarray) -> umsgpack.Ext:
    """``array`` as a float32 typed array for meshcat's viewer, row-major."""
    return umsgpack.Ext(FLOAT32, np.ascontiguousarray(array, dtype=np.float32).tobytes())


def vertex_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Unit normal at each vertex: the area-weighted mean of its faces' normals, (N, 3).

    ``n_v = Σ_f (b_f − a_f) × (c_f − a_f) / ‖·‖`` over the faces ``f`` that hold ``v``; a
    vertex of no face gets ``+z``.
    """
    a, b, c = (vertices[faces[:, k]] for k in range(3))
    face_normals = np.cross(b - a, c - a)  # its length is twice the face's area
    normals = np.zeros_like(vertices)
    for k in range(3):
        np.add.at(normals, faces[:, k], face_normals)
    length = np.linalg.norm(normals, axis=1, keepdims=True)
    return np.where(length > 0.0, normals / np.where(length > 0.0, length, 1.0), [0.0, 0.0, 1.0])


def triangles_json(uuid: str, vertices: np.ndarray, faces: np.ndarray) -> dict:
    """three.js ``BufferGeometry`` JSON of a triangle mesh with its vertex normals.

    Args:
        uuid: The geometry's identifier, by which meshes refer to it.
        vertices: Vertex positions, (N, 3), m.
        faces: Vertex indices of each triangle, (M, 3).
    """
    vertices = np.asarray(vertices, dtype=float)
    faces = np.asarray(faces, dtype=np.int64)
    index_type = np.uint16 if len(vertices) <= np.iinfo(np.uint16).max else np.uint32
    name, code = INDEX_TYPES[index_type]

    def attribute(values: np.ndarray) -> dict:
        return {"itemSize": 3, "type": "Float32Array", "array": packed(values)}

    return {
        "uuid": uuid,
        "type": "BufferGeometry",
        "data": {
            "attributes": {
                "position": attribute(vertices),
                "normal": attribute(vertex_normals(vertices, faces)),
            },
            "index": {
                "itemSize": 1,
                "type": name,
                "array": umsgpack.Ext(code, faces.astype(index_type).tobytes()),
                "normalized": False,
            },
        },
    }


COLLADA = {"c": "http://www.collada.org/2005/11/COLLADASchema"}
"""XML namespace of Collada files."""


def geometry_color(geometry_object: pin.GeometryObject) -> tuple[float, ...]:
    """The one colour a geometry is drawn in, RGBA in [0, 1].

    The URDF's colour if it gives one; else, for a Collada mesh, the diffuse colour of the
    file's first material (a mesh of several materials is drawn in that one: the price of
    sending each mesh once as triangles); else Pinocchio's default grey.
    """
    path = geometry_object.meshPath
    if not geometry_object.overrideMaterial and PurePath(path).suffix.lower() == ".dae":
        try:
            color = ElementTree.parse(path).find(".//c:effect//c:diffuse/c:color", COLLADA)
        except (OSError, ElementTree.ParseError):
            color = None
        if color is not None and color.text is not None:
            values = [float(x) for x in color.text.split()]
            if len(values) == 4:
                return tuple(values)
    return tuple(float(c) for c in geometry_object.meshColor)


def rgb_int(rgba: tuple[float, ...]) -> int:
    """``0xRRGGBB`` of an RGBA colour in [0, 1]."""
    red, green, blue = (round(255 * float(c)) for c in rgba[:3])
    return (red << 16) | (green << 8) | blue


def _material_json(uuid: str, rgba: tuple[float, ...]) -> dict:
    """A Phong material of colour ``rgba``, translucent when its alpha is below 1."""
    material = mg.MeshPhongMaterial(
        color=rgb_int(rgba),
        transparent=rgba[3] < 1.0,
        opacity=float(rgba[3]),
    )
    return {**material.lower({}), "uuid": uuid}


@dataclass(frozen=True)
class Copy:
    """One copy of the robot: where its base stands and how it is coloured."""

    name: str
    """Its name, part of its nodes' names (no ``.``, ``/``, ``:``, ``[`` or ``]``)."""

    base: np.ndarray
    """Pose of its base in the scene, 4x4 homogeneous, m."""

    rgba: tuple[float, ...] | None
    """One colour for all its geometry, RGBA in [0, 1]; ``None``: each geometry's own."""

    q: np.ndarray
    """Configuration it is drawn at before any animation plays, (nq,)."""


class RobotCopies(mg.Object):
    """Copies of one robot's visual geometry, as one meshcat object that sends each mesh once."""

    def __init__(self, model: pin.Model, geometry: pin.GeometryModel, copies: list[Copy]) -> None:
        """Prepare the geometry of ``copies`` (posed later by :meth:`placements`).

        A geometry meshcat cannot draw (an octree, a height field without triangles) is left
        out with a warning naming it, as Pinocchio's own viewer does.
        """
        mg.SceneElement.__init__(self)
        self.model = model
        self.geometry = geometry
        self.copies = copies
        self._data = model.createData()
        self._geometry_data = geometry.createData()
        self._shapes: dict[object, dict] = {}  # mesh file or geometry index -> geometry JSON
        self._drawn: list[tuple[int, object, np.ndarray]] = []  # index, shape key, fixed matrix
        viewer = MeshcatVisualizer(model, None, geometry)
        for index, geometry_object in enumerate(geometry.geometryObjects):
            drawn = self._shape(viewer, index, geometry_object)
            if drawn is None:
                warnings.warn(
                    f"geometry '{geometry_object.name}' cannot be drawn in meshcat: left out",
                    stacklevel=2,
                )
                continue
            self._drawn.append((index, *drawn))
        self._colors = {
            index: geometry_color(geometry.geometryObjects[index]) for index, *_ in self._drawn
        }

    def _shape(
        self, viewer: MeshcatVisualizer, index: int, geometry_object: pin.GeometryObject
    ) -> tuple[object, np.ndarray] | None:
        """Key of the geometry's shape in :attr:`_shapes` (added if new) and its fixed matrix."""
        shape = geometry_object.geometry
        if isinstance(shape, coal.ShapeBase):
            meshcat_geometry = viewer.loadPrimitive(geometry_object)
            scale = np.diag([*geometry_object.meshScale, 1.0])
            fixed = meshcat_geometry.intrinsic_transform() @ scale
            key = index
        elif isinstance(shape, (coal.BVHModelBase, coal.Convex)):
            path, scale = geometry_object.meshPath, tuple(geometry_object.meshScale)
            key = (path, scale) if path else index
            meshcat_geometry = None if key in self._shapes else loadMesh(shape)
            fixed = np.eye(4)  # Pinocchio scaled the vertices as it loaded the mesh
        else:
            return None
        if key not in self._shapes:
            uuid = f"shape-{len(self._shapes)}"
            if isinstance(meshcat_geometry, mg.TriangularMeshGeometry):
                self._shapes[key] = triangles_json(
                    uuid, meshcat_geometry.vertices, meshcat_geometry.faces
                )
            elif isinstance(meshcat_geometry, mg.Geometry):
                self._shapes[key] = {**meshcat_geometry.lower({}), "uuid": uuid}
            else:
                return None  # points: a mesh without triangles
        return key, fixed

    @staticmethod
    def node(copy: str, index: int) -> str:
        """Name of the group that poses geometry ``index`` of copy ``copy``."""
        return f"{copy}_{index}"

    def placements(self, q: np.ndarray) -> dict[int, np.ndarray]:
        """Pose of each drawn geometry at configuration ``q``, in its copy's base frame, 4x4."""
        pin.forwardKinematics(self.model, self._data, q)
        pin.updateGeometryPlacements(self.model, self._data, self.geometry, self._geometry_data)
        return {index: self._geometry_data.oMg[index].homogeneous for index, _, _ in self._drawn}

    def lower(self) -> dict:
        """three.js JSON of every copy, each posed at its :attr:`Copy.q`."""
        materials: dict[tuple[float, ...], str] = {}
        copies = []
        for copy in self.copies:
            placed = self.placements(copy.q)
            groups = []
            for index, key, fixed in self._drawn:
                rgba = self._colors[index] if copy.rgba is None else tuple(copy.rgba)
                material = materials.setdefault(rgba, f"material-{len(materials)}")
                mesh = {
                    "uuid": f"{copy.name}-{index}-mesh",
                    "type": "Mesh",
                    "geometry": self._shapes[key]["uuid"],
                    "material": material,
                    "matrix": list(fixed.T.flatten()),  # three.js: column-major
                }
                groups.append(
                    {
                        "uuid": f"{copy.name}-{index}",
                        "type": "Group",
                        "name": self.node(copy.name, index),
                        "matrix": list(placed[index].T.flatten()),
                        "children": [mesh],
                    }
                )
            copies.append(
                {
                    "uuid": f"{copy.name}-base",
                    "type": "Group",
                    "name": copy.name,
                    "matrix": list(np.asarray(copy.base).T.flatten()),
                    "children": groups,
                }
            )
        return {
            "metadata": {"version": 4.5, "type": "Object"},
            "geometries": list(self._shapes.values()),
            "materials": [_material_json(uuid, rgba) for rgba, uuid in materials.items()],
            "object": {
                "uuid": "robots",
                "type": "Group",
                "name": "robots",
                "matrix": list(np.eye(4).flatten()),
                "children": copies,
            },
        }


class Keyframes:
    """A meshcat animation of poses, its keys as packed arrays (meshcat's own stores each key
    as a map of doubles, 2.5 times the bytes).

    Each track moves one object: the root of a meshcat node (``node=""``) or a named object
    inside it (three.js finds it by name).
    """

    def __init__(self, fps: float) -> None:
        """An empty animation of ``fps`` frames per second, 1/s."""
        self.fps = fps
        self._poses: dict[tuple[str, str], list[np.ndarray]] = {}

    def add(self, path: str, node: str, pose: np.ndarray) -> None:
        """Append the next frame's ``pose`` (4x4, m) of object ``node`` under meshcat ``path``."""
        self._poses.setdefault((path, node), []).append(pose)

    def lower(self) -> list[dict]:
        """The animation as meshcat's ``set_animation`` command carries it.

        Every track is as long as the longest, its last pose held: meshcat loops each clip
        over its own length, so a run that stopped early (diverged) would otherwise loop
        faster than the others.
        """
        clips: dict[str, list[dict]] = {}
        frames = max((len(poses) for poses in self._poses.values()), default=0)
        for (path, node), poses in self._poses.items():
            poses = np.asarray(poses + [poses[-1]] * (frames - len(poses)))
            times = packed(np.arange(len(poses)))  # in frames: the clip's fps scales them
            quaternions = [pin.Quaternion(pose[:3, :3]).coeffs() for pose in poses]  # x y z w
            clips.setdefault(path, []).extend(
                [
                    {
                        "name": f"{node}.position",
                        "type": "vector3",
                        "times": times,
                        "values": packed(poses[:, :3, 3]),
                    },
                    {
                        "name": f"{node}.quaternion",
                        "type": "quaternion",
                        "times": times,
                        "values": packed(np.array(quaternions)),
                    },
                ]
            )
        return [
            {"path": path, "clip": {"fps": self.fps, "name": "default", "tracks": tracks}}
            for path, tracks in clips.items()
        ]
