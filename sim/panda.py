"""Find the Panda description installed by `example-robot-data` and load it as an MjSpec."""

from __future__ import annotations

import functools
import importlib.metadata
from pathlib import Path

import mujoco

_URDF_SUFFIX = "panda_description/urdf/panda.urdf"
_REMOVED_BODIES = (
    "panda_link8",
    "panda_hand",
    "panda_hand_tcp",
    "panda_leftfinger",
    "panda_rightfinger",
)
FLANGE_OFFSET = 0.107
"""Distance from the link7 frame to the flange along link7's z axis [m] (URDF `panda_joint8`)."""


@functools.cache
def find_panda_urdf() -> Path:
    """Path of ``panda.urdf`` inside the installed `example-robot-data` distribution.

    Raises:
        FileNotFoundError: if the package is not installed or does not ship the Panda.
    """
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError as exc:
        raise FileNotFoundError(
            "the Panda model comes from the `example-robot-data` package; install it with "
            "`pip install example-robot-data`"
        ) from exc
    for file in dist.files or ():
        if str(file).endswith(_URDF_SUFFIX):
            path = Path(str(dist.locate_file(file))).resolve()
            if path.is_file():
                return path
    raise FileNotFoundError(f"`example-robot-data` is installed but has no {_URDF_SUFFIX}")


def panda_description_dir() -> Path:
    """The ``panda_description`` folder (URDF, meshes, SRDF, LICENSE)."""
    return find_panda_urdf().parent.parent


def build_panda_spec(*, armature: float, torque_limits: tuple[float, ...]) -> mujoco.MjSpec:
    """Load one Panda arm (7 joints, no hand or fingers) from the URDF.

    Mesh file names are made absolute, so the spec (and any MJCF written from it) resolves its
    meshes on this machine without a mesh directory. The hand and fingers are removed: the flange
    carries a paddle instead (added by the arena). Joint limits are enforced and every joint gets
    `armature`; the torque limits become the joints' actuator force ranges.
    """
    urdf = find_panda_urdf()
    spec = mujoco.MjSpec.from_file(str(urdf))
    mesh_root = urdf.parent.parent / "meshes" / "collision"
    for mesh in spec.meshes:
        mesh.file = str(mesh_root / Path(mesh.file).name)
    for name in _REMOVED_BODIES:
        body = spec.body(name)
        if body is not None:
            spec.delete(body)
    for eq in list(spec.equalities):
        spec.delete(eq)
    spec.compiler.fusestatic = False
    for body in spec.bodies:
        for k, geom in enumerate(body.geoms):
            geom.name = f"{body.name}_collision{k}"
    arm_joints = [j for j in spec.joints if j.type == mujoco.mjtJoint.mjJNT_HINGE]
    if len(arm_joints) != len(torque_limits):
        raise ValueError(
            f"expected {len(torque_limits)} arm joints in {urdf}, found {len(arm_joints)}"
        )
    for joint, limit in zip(arm_joints, torque_limits):
        joint.armature = armature
        joint.limited = mujoco.mjtLimited.mjLIMITED_TRUE
        joint.actfrclimited = mujoco.mjtLimited.mjLIMITED_TRUE
        joint.actfrcrange = [-limit, limit]
    return spec
