"""The built-in Go1 against MuJoCo Menagerie's, and model resolution without downloads."""

from __future__ import annotations

from pathlib import Path

import mujoco
import mujoco_menagerie._cache as cache_module
import numpy as np
import pytest

from stages.validate_go1.builtin_model import builtin_go1_xml
from stages.validate_go1.errors import ModelError
from stages.validate_go1.go1_constants import HOME_JOINTS, JOINT_NAMES, ROOT_BODY
from stages.validate_go1.model import resolve_go1


def _collision(m: mujoco.MjModel) -> np.ndarray:
    rows = []
    for i in range(m.ngeom):
        if m.geom_contype[i] or m.geom_conaffinity[i]:
            rows.append(
                [m.geom_bodyid[i], m.geom_type[i], *m.geom_size[i], *m.geom_pos[i], *m.geom_quat[i],
                 *m.geom_friction[i], m.geom_condim[i], m.geom_priority[i], *m.geom_solimp[i]]
            )  # fmt: skip
    return np.array(rows)


def _standing_height(m: mujoco.MjModel) -> float:
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    for _ in range(1000):  # 2 s under gravity at the home pose
        mujoco.mj_step(m, d)
    return float(d.qpos[2])


def _with_floor(xml_spec: mujoco.MjSpec) -> mujoco.MjModel:
    xml_spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[5, 5, 0.1])
    return xml_spec.compile()


@pytest.fixture
def pair(menagerie_root: Path) -> tuple[mujoco.MjModel, mujoco.MjModel]:
    ours = mujoco.MjModel.from_xml_string(builtin_go1_xml())
    theirs = mujoco.MjModel.from_xml_path(str(menagerie_root / "unitree_go1" / "go1.xml"))
    return ours, theirs


def test_builtin_matches_menagerie_parameters(pair: tuple[mujoco.MjModel, mujoco.MjModel]) -> None:
    ours, theirs = pair
    assert [ours.body(i).name for i in range(ours.nbody)] == [
        theirs.body(i).name for i in range(theirs.nbody)
    ]
    assert [ours.joint(i).name for i in range(1, ours.njnt)] == list(JOINT_NAMES)
    for field in (
        "body_mass", "body_pos", "body_quat", "body_ipos", "body_iquat", "body_inertia",
        "jnt_range", "jnt_axis", "jnt_pos", "dof_damping", "dof_armature", "dof_frictionloss",
        "actuator_gainprm", "actuator_biasprm", "actuator_forcerange", "actuator_ctrlrange", "key_qpos",
    ):  # fmt: skip
        np.testing.assert_allclose(getattr(ours, field), getattr(theirs, field), atol=1e-9, err_msg=field)
    np.testing.assert_allclose(_collision(ours), _collision(theirs), atol=1e-9)
    assert ours.opt.cone == theirs.opt.cone and ours.opt.impratio == theirs.opt.impratio
    assert ours.opt.timestep == theirs.opt.timestep == 0.002
    np.testing.assert_allclose(ours.key_ctrl[0], HOME_JOINTS)


def test_builtin_stands_as_high_as_menagerie(menagerie_root: Path) -> None:
    ours = _with_floor(mujoco.MjSpec.from_string(builtin_go1_xml()))
    theirs = _with_floor(mujoco.MjSpec.from_file(str(menagerie_root / "unitree_go1" / "go1.xml")))
    h_ours, h_theirs = _standing_height(ours), _standing_height(theirs)
    assert 0.22 < h_theirs < 0.3
    assert abs(h_ours - h_theirs) < 1e-3
    assert ours.body(ROOT_BODY).id == theirs.body(ROOT_BODY).id


def test_auto_uses_menagerie_root(menagerie_root: Path) -> None:
    robot = resolve_go1("auto", menagerie_root)
    assert robot.source == "menagerie"
    assert robot.xml_path == menagerie_root / "unitree_go1" / "go1.xml"
    assert robot.spec().compile().nu == 12


def test_auto_falls_back_without_downloading(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    def no_download(*args: object, **kwargs: object) -> None:
        raise AssertionError("a download was attempted")

    monkeypatch.setattr(cache_module, "_download", no_download)
    monkeypatch.delenv("MENAGERIE_ROOT", raising=False)
    robot = resolve_go1("auto", None, tmp_path / "empty-cache")
    assert robot.source == "builtin"
    assert "not in the Menagerie cache" in robot.note
    assert robot.spec().compile().nu == 12


def test_broken_root_falls_back_or_refuses(tmp_path: Path) -> None:
    assert resolve_go1("auto", tmp_path).source == "builtin"
    with pytest.raises(ModelError, match="use --model builtin"):
        resolve_go1("menagerie", tmp_path)
    (tmp_path / "unitree_go1").mkdir()
    (tmp_path / "unitree_go1" / "go1.xml").write_text("<mujoco><worldbody><geom/></mujoco>")
    robot = resolve_go1("auto", tmp_path)
    assert robot.source == "builtin" and "does not compile" in robot.note
