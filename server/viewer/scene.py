"""The arena in viser from the match's ``scene`` description: one batched mesh per unique
geometry (one instance per body carrying it), all poses of a frame set in one atomic batch.

Only the wire description is used: meshes are loaded (with trimesh) from the viewer's own install
of ``example-robot-data`` when it has one, else fetched from the match (``scene/mesh/<name>``).
"""

from __future__ import annotations

import io
from collections.abc import Callable
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path

import numpy as np
import trimesh
import viser

TEAM_RGB = {"red": (214, 48, 49), "blue": (9, 132, 227)}


def _quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton products of (n, 4) wxyz quaternion stacks."""
    w1, x1, y1, z1 = a.T
    w2, x2, y2, z2 = b.T
    return np.stack(
        [
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        ],
        axis=1,
    )


def _rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate vectors (n, 3) by quaternions (n, 4) wxyz."""
    w, u = q[:, :1], q[:, 1:]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def find_mesh_root() -> Path | None:
    """The ``robots`` folder of this machine's ``example-robot-data``, if installed."""
    try:
        dist = metadata.distribution("example-robot-data")
    except metadata.PackageNotFoundError:
        return None
    for file in dist.files or ():
        text = str(file)
        if text.endswith("panda_description/urdf/panda.urdf"):
            path = Path(str(dist.locate_file(file))).resolve()
            return path.parent.parent.parent
    return None


def _primitive(geom: dict) -> trimesh.Trimesh | None:
    size = geom["size"]
    kind = geom["type"]
    if kind == "sphere":
        return trimesh.creation.icosphere(subdivisions=2, radius=size[0])
    if kind == "capsule":
        return trimesh.creation.capsule(height=2 * size[1], radius=size[0], count=[12, 12])
    if kind == "cylinder":
        return trimesh.creation.cylinder(radius=size[0], height=2 * size[1], sections=48)
    if kind == "box":
        return trimesh.creation.box(extents=[2 * s for s in size])
    if kind == "ellipsoid":
        sphere = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
        sphere.apply_scale(size)
        return sphere
    return None


@dataclass(eq=False)
class _Batch:
    """Instances of one geometry: which body each follows and its pose in that body."""

    handle: viser.BatchedMeshHandle
    bodies: list[int] = field(default_factory=list)
    local_pos: list[list[float]] = field(default_factory=list)
    local_wxyz: list[list[float]] = field(default_factory=list)


class ArenaScene:
    """Builds the arena once; `update` moves it to a state message's poses."""

    def __init__(
        self,
        server: viser.ViserServer,
        scene: dict,
        fetch_mesh: Callable[[str], bytes],
    ) -> None:
        self.server = server
        self.body_names = [b["name"] for b in scene["bodies"]]
        root = find_mesh_root()
        groups: dict[tuple, tuple[trimesh.Trimesh, tuple[int, ...], list]] = {}
        for index, body in enumerate(scene["bodies"]):
            for geom in body["geoms"]:
                if geom["type"] == "plane":
                    continue  # The ground is drawn as a court below.
                teamed = "paddle" in geom["name"] or body["name"].endswith("panda_link0")
                color = TEAM_RGB.get(body["team"] or "") if teamed else None  # Paddle, base.
                rgb = color or tuple(int(255 * c) for c in geom["rgba"][:3])
                if geom["type"] == "mesh":
                    name = geom["visual_mesh"]
                    key: tuple = ("mesh", name, rgb)
                    if key not in groups:
                        groups[key] = (self._load_mesh(name, root, fetch_mesh), rgb, [])
                else:
                    key = (geom["type"], tuple(round(s, 6) for s in geom["size"]), rgb)
                    if key not in groups:
                        mesh = _primitive(geom)
                        if mesh is None:
                            continue
                        groups[key] = (mesh, rgb, [])
                groups[key][2].append((index, geom["pos"], geom["wxyz"]))
        self._batches: list[_Batch] = []
        for k, (mesh, rgb, instances) in enumerate(groups.values()):
            n = len(instances)
            handle = server.scene.add_batched_meshes_simple(
                f"/arena/g{k}",
                vertices=np.asarray(mesh.vertices, dtype=np.float32),
                faces=np.asarray(mesh.faces, dtype=np.uint32),
                batched_wxyzs=np.tile([1.0, 0.0, 0.0, 0.0], (n, 1)),
                batched_positions=np.zeros((n, 3)),
                batched_colors=np.tile(np.asarray(rgb, dtype=np.uint8), (n, 1)),
                flat_shading=False,
            )
            batch = _Batch(handle=handle)
            for body, pos, wxyz in instances:
                batch.bodies.append(body)
                batch.local_pos.append(pos)
                batch.local_wxyz.append(wxyz)
            self._batches.append(batch)
        self._body_idx = [np.asarray(b.bodies) for b in self._batches]
        self._lpos = [np.asarray(b.local_pos, dtype=float) for b in self._batches]
        self._lquat = [np.asarray(b.local_wxyz, dtype=float) for b in self._batches]
        self._court: list[viser.SceneNodeHandle] = []
        self._add_court()

    @staticmethod
    def _load_mesh(name: str, root: Path | None, fetch: Callable[[str], bytes]) -> trimesh.Trimesh:
        if root is not None and (root / name).is_file():
            loaded = trimesh.load(root / name, force="mesh")
        else:
            data = fetch(name)
            loaded = trimesh.load(io.BytesIO(data), file_type=Path(name).suffix[1:], force="mesh")
        assert isinstance(loaded, trimesh.Trimesh)
        return loaded

    def remove(self) -> None:
        """Take the arena out of the scene (another match is about to be drawn)."""
        for batch in self._batches:
            batch.handle.remove()
        for handle in self._court:
            handle.remove()
        self._batches, self._court = [], []

    def _add_court(self) -> None:
        scene = self.server.scene
        ring = trimesh.creation.annulus(r_min=1.97, r_max=2.0, height=0.002, sections=96)
        self._court = [
            scene.add_box("/court/ground", color=(52, 120, 60), dimensions=(6.0, 6.0, 0.01),
                          position=(0.0, 0.0, -0.005)),
            scene.add_mesh_simple("/court/zone", vertices=ring.vertices, faces=ring.faces,
                                  color=(240, 240, 240), position=(0.0, 0.0, 0.001)),
        ]  # fmt: skip

    def update(self, poses: np.ndarray) -> None:
        """Move every instance to its body's pose; `poses` is the state message's (n, 7)."""
        pos, wxyz = poses[:, :3].astype(float), poses[:, 3:].astype(float)
        with self.server.atomic():
            for batch, idx, lpos, lquat in zip(self._batches, self._body_idx, self._lpos,
                                               self._lquat):  # fmt: skip
                q = wxyz[idx]
                batch.handle.batched_positions = pos[idx] + _rotate(q, lpos)
                batch.handle.batched_wxyzs = _quat_mul(q, lquat)
