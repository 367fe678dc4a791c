"""Write the arena as a standalone MJCF file."""

from __future__ import annotations

from pathlib import Path

import mujoco

from sim.arena import build_arena_spec
from sim.config import ArenaConfig


def write_mjcf(path: str | Path, cfg: ArenaConfig | None = None) -> Path:
    """Write the arena to `path` as MJCF; mesh files are absolute paths into `example-robot-data`.

    The file loads with plain ``mujoco.MjModel.from_xml_path`` on any machine where the same
    `example-robot-data` installation exists.
    """
    spec = build_arena_spec(cfg)
    spec.compile()
    path = Path(path).expanduser().resolve()
    if path.suffix.lower() != ".xml":
        raise ValueError(f"`out` must end in .xml, got {str(path)!r}")
    if not path.parent.is_dir():
        raise ValueError(f"`out` folder {str(path.parent)!r} does not exist")
    path.write_text(spec.to_xml())
    # Check that the file stands alone before reporting success.
    mujoco.MjModel.from_xml_path(str(path))
    return path
