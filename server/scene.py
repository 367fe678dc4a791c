"""The static scene of a match as JSON: what a viewer needs to draw the arena with the poses of the
state stream (bodies in the stream's order, their geoms in body coordinates, meshes by name)."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from server.wire.codec import SCHEMA_VERSION
from sim.constants import NUM_ROBOTS, ROBOT_TEAM, robot_prefix
from sim.panda import panda_description_dir

_GEOM_TYPES: dict[int, str] = {
    int(mujoco.mjtGeom.mjGEOM_PLANE): "plane",
    int(mujoco.mjtGeom.mjGEOM_SPHERE): "sphere",
    int(mujoco.mjtGeom.mjGEOM_CAPSULE): "capsule",
    int(mujoco.mjtGeom.mjGEOM_CYLINDER): "cylinder",
    int(mujoco.mjtGeom.mjGEOM_BOX): "box",
    int(mujoco.mjtGeom.mjGEOM_ELLIPSOID): "ellipsoid",
    int(mujoco.mjtGeom.mjGEOM_MESH): "mesh",
}
PACKAGE = "example-robot-data"
"""The package whose ``robots/`` folder the mesh names are relative to."""


def _team(body_name: str) -> str | None:
    for robot in range(NUM_ROBOTS):
        if body_name.startswith(robot_prefix(robot)):
            return ROBOT_TEAM[robot].value
    return None


def _mesh_names(mj_model: mujoco.MjModel, mesh_id: int) -> dict[str, str]:
    """Package-relative names of a Panda mesh: the collision STL simulated, the visual DAE."""
    link = mj_model.mesh(mesh_id).name.split("/")[-1]
    return {
        "mesh": f"panda_description/meshes/collision/{link}.stl",
        "visual_mesh": f"panda_description/meshes/visual/{link}.dae",
    }


def _mesh_file_pose(mj_model: mujoco.MjModel, geom: int, mesh: int) -> tuple[list, list]:
    """Pose of the mesh file's own frame in the body: MuJoCo moves a mesh's vertices to its
    inertial frame (``mesh_pos``, ``mesh_quat``) and the geom frame with them."""
    inv_pos, inv_quat = np.zeros(3), np.zeros(4)
    mujoco.mju_negPose(inv_pos, inv_quat, mj_model.mesh_pos[mesh], mj_model.mesh_quat[mesh])
    pos, quat = np.zeros(3), np.zeros(4)
    mujoco.mju_mulPose(pos, quat, mj_model.geom_pos[geom], mj_model.geom_quat[geom], inv_pos,
                       inv_quat)  # fmt: skip
    return [float(x) for x in pos], [float(x) for x in quat]


def build_scene(mj_model: mujoco.MjModel, *, match_id: str) -> dict:
    """The scene JSON object (documented in the README's protocol section)."""
    bodies = []
    for b in range(1, mj_model.nbody):
        body = mj_model.body(b)
        geoms = []
        for g in range(int(body.geomadr[0]), int(body.geomadr[0] + body.geomnum[0])):
            kind = _GEOM_TYPES.get(int(mj_model.geom_type[g]))
            if kind is None:
                continue
            geom = {
                "name": mj_model.geom(g).name,
                "type": kind,
                "size": [float(x) for x in mj_model.geom_size[g]],
                "pos": [float(x) for x in mj_model.geom_pos[g]],
                "wxyz": [float(x) for x in mj_model.geom_quat[g]],
                "rgba": [float(x) for x in mj_model.geom_rgba[g]],
            }
            if kind == "mesh":
                mesh = int(mj_model.geom_dataid[g])
                geom.update(_mesh_names(mj_model, mesh))
                geom["pos"], geom["wxyz"] = _mesh_file_pose(mj_model, g, mesh)
                geom["size"] = [1.0, 1.0, 1.0]  # The file's own scale.
            geoms.append(geom)
        bodies.append({"name": body.name, "team": _team(body.name), "geoms": geoms})
    return {
        "schema": SCHEMA_VERSION,
        "match_id": match_id,
        "units": "m, rad; quaternions w, x, y, z",
        "mesh_package": PACKAGE,
        "mesh_root": "robots",
        "bodies": bodies,
        "teams": {"red": [0, 3], "blue": [1, 2]},
    }


def read_mesh(name: str) -> bytes:
    """The bytes of mesh `name` (a scene mesh name); ``ValueError`` for any other name."""
    root = panda_description_dir()
    parts = name.split("/")
    if (
        len(parts) != 4
        or parts[:2] != ["panda_description", "meshes"]
        or parts[2] not in ("collision", "visual")
        or "/" in parts[3]
        or parts[3].startswith(".")
    ):
        raise ValueError(
            f"unknown mesh {name!r}; names look like panda_description/meshes/visual/link0.dae"
        )
    path = Path(root, *parts[1:])
    if not path.is_file():
        raise ValueError(f"unknown mesh {name!r}")
    return path.read_bytes()
