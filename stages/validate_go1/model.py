"""Find the Go1 model: MuJoCo Menagerie's ``unitree_go1`` if it is on this machine, else the built-in one.

Resolution never downloads. The ``mujoco_menagerie`` package is asked for ``unitree_go1`` with the given
root (``MENAGERIE_ROOT``) and cache folder (``MENAGERIE_CACHE_DIR``, or the package's default cache); a
model is used only when the root holds it or the cache has it published. Any Menagerie error (no such
folder, a broken cache, a model that does not compile) falls back to the built-in model with the reason
recorded, unless the caller insisted on Menagerie.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import mujoco

from stages.validate_go1.builtin_model import builtin_go1_xml
from stages.validate_go1.config import ModelChoice
from stages.validate_go1.errors import ModelError

__all__ = ["ModelChoice", "RobotModel", "resolve_go1"]

MENAGERIE_NAME = "unitree_go1"


@dataclass(frozen=True)
class RobotModel:
    """Where the robot MJCF comes from: a Menagerie file, or the built-in text."""

    source: Literal["menagerie", "builtin"]
    xml_path: Path | None
    note: str  # why this one was chosen

    def spec(self) -> mujoco.MjSpec:
        """A fresh, editable spec of the robot alone (no floor, no room)."""
        if self.xml_path is None:
            return mujoco.MjSpec.from_string(builtin_go1_xml())
        return mujoco.MjSpec.from_file(str(self.xml_path))


def _menagerie_xml(root: Path | None, cache_dir: Path | None) -> Path:
    """The Menagerie ``go1.xml`` from the root or the published cache; raises ModelError otherwise."""
    try:
        import mujoco_menagerie as mm  # noqa: PLC0415 - optional at run time: its absence is a fallback

        robot = mm.get(MENAGERIE_NAME)
        cache = mm.Cache(dir=cache_dir, root=root)
        if cache.root is None and not cache.is_cached(robot):
            msg = (
                f"{MENAGERIE_NAME} is not in the Menagerie cache {cache.dir} and downloads are not attempted"
            )
            raise ModelError(msg)
        xml = Path(robot.xml(robot.default_model, cache))
    except ImportError as err:
        msg = f"the mujoco_menagerie package is not installed ({err})"
        raise ModelError(msg) from err
    except ModelError:
        raise
    except Exception as err:  # the package's MenagerieError family, and OS errors under a broken root
        msg = f"Menagerie could not resolve {MENAGERIE_NAME}: {err}"
        raise ModelError(msg) from err
    if not xml.is_file():
        msg = f"{xml}: Menagerie's Go1 file is missing; set MENAGERIE_ROOT to a folder holding unitree_go1/"
        raise ModelError(msg)
    try:
        mujoco.MjSpec.from_file(str(xml)).compile()
    except Exception as err:  # mujoco raises ValueError for XML and mesh errors
        msg = f"{xml}: Menagerie's Go1 does not compile ({str(err).splitlines()[0]})"
        raise ModelError(msg) from err
    return xml


def resolve_go1(
    choice: ModelChoice = "auto", root: Path | None = None, cache_dir: Path | None = None
) -> RobotModel:
    """The Go1 to simulate. ``auto`` prefers Menagerie and falls back; ``menagerie`` raises ModelError
    when it cannot be had; ``builtin`` never looks."""
    if choice == "builtin":
        return RobotModel("builtin", None, "built-in model requested")
    try:
        xml = _menagerie_xml(root, cache_dir)
    except ModelError as err:
        if choice == "menagerie":
            msg = f"{err}; use --model builtin or auto to fall back to the built-in Go1"
            raise ModelError(msg) from err
        return RobotModel("builtin", None, f"built-in model ({err})")
    return RobotModel("menagerie", xml, f"MuJoCo Menagerie {MENAGERIE_NAME} at {xml.parent}")
