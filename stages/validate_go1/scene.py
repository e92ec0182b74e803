"""The validation scene: a walled room like DeFINE's, a light, the goal, the Go1 at its start.

Frame ``room`` as in docs/FORMAT.md: z up, origin at the room centre. The room is ``size_x`` by
``size_y`` metres of floor with four 1 m high walls just outside it (their inner faces at ``+-size/2``),
optional box obstacles, a MuJoCo point light with a glowing (emissive) sphere on a mocap body (``light``:
the episode moves it along the scenario's orbit; a mocap body has no effect on the physics), and a flat
disc marking the goal circle (for the viewer: the robot senses only the light). Walls, obstacles and the
floor are the only geoms in group 0 (the robot's are in groups 1-3), so a sensing ray restricted to
group 0 sees exactly what can occlude the light. The light sphere and the goal disc do not collide.
Randomisation (friction, trunk mass) edits the compiled model; it never moves the robot.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from stages.validate_go1.go1_constants import FEET, HOME_JOINTS, ROOT_BODY
from stages.validate_go1.model import RobotModel

__all__ = ["OCCLUDER_GROUP", "Scene", "SceneSpec", "build_scene"]

OCCLUDER_GROUP = 0  # geom group of walls and obstacles (what blocks the light)
_MARKER_GROUP = 4  # light sphere and goal disc: never collide, never occlude
WALL_HEIGHT = 1.0
WALL_THICKNESS = 0.1
LIGHT_RADIUS = 0.06


@dataclass(frozen=True)
class SceneSpec:
    """What the scene holds (metres, radians)."""

    room_size: tuple[float, float]
    light: tuple[float, float, float]  # where the light starts
    goal: tuple[float, float]
    goal_radius: float
    obstacles: tuple[tuple[float, float, float, float], ...] = ()  # (cx, cy, half_x, half_y) boxes


@dataclass
class Scene:
    """A compiled scene and the ids the episode loop needs."""

    model: mujoco.MjModel
    spec: SceneSpec
    trunk: int  # body id
    head: int  # site id: where the light sensor sits
    feet: tuple[int, ...]  # foot geom ids
    floor: int
    light_mocap: int  # mocap index of the light's body
    walls: frozenset[int]  # wall and obstacle geom ids
    robot_geoms: frozenset[int]
    nominal_mass: float
    nominal_friction: np.ndarray  # (nfeet + 1, 3): feet then floor

    def reset(self, data: mujoco.MjData, start: tuple[float, float, float], height: float = 0.28) -> None:
        """Put the Go1 standing at ``start`` = (x, y, yaw), at rest, joints at the home pose."""
        mujoco.mj_resetData(self.model, data)
        data.mocap_pos[self.light_mocap] = self.spec.light
        x, y, yaw = start
        data.qpos[:3] = (x, y, height)
        data.qpos[3:7] = (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))
        data.qpos[7:19] = HOME_JOINTS
        data.ctrl[:12] = HOME_JOINTS
        mujoco.mj_forward(self.model, data)

    def randomise(self, friction_scale: float, trunk_mass_delta: float) -> None:
        """Scale foot and floor friction and add mass to the trunk (inertia scaled alike)."""
        m = self.model
        ids = [*self.feet, self.floor]
        m.geom_friction[ids] = self.nominal_friction * friction_scale
        ratio = (self.nominal_mass + trunk_mass_delta) / m.body_mass[self.trunk]
        m.body_mass[self.trunk] *= ratio
        m.body_inertia[self.trunk] *= ratio


def _add_box(body: mujoco.MjsBody, name: str, pos: list[float], half: list[float], rgba: list[float]) -> None:
    body.add_geom(
        name=name,
        type=mujoco.mjtGeom.mjGEOM_BOX,
        pos=pos,
        size=half,
        rgba=rgba,
        group=OCCLUDER_GROUP,
    )


def build_scene(robot: RobotModel, spec: SceneSpec) -> Scene:
    """Compile the robot into the room described by ``spec``."""
    s = robot.spec()
    s.modelname = "go1_validation"
    world = s.worldbody
    sx, sy = spec.room_size
    world.add_geom(
        name="floor",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[sx / 2 + 1.0, sy / 2 + 1.0, 0.05],
        rgba=[0.55, 0.55, 0.5, 1],
        group=OCCLUDER_GROUP,
    )
    grey = [0.7, 0.72, 0.75, 1]
    t, h = WALL_THICKNESS / 2, WALL_HEIGHT / 2
    _add_box(world, "wall_east", [sx / 2 + t, 0, h], [t, sy / 2 + 2 * t, h], grey)
    _add_box(world, "wall_west", [-sx / 2 - t, 0, h], [t, sy / 2 + 2 * t, h], grey)
    _add_box(world, "wall_north", [0, sy / 2 + t, h], [sx / 2, t, h], grey)
    _add_box(world, "wall_south", [0, -sy / 2 - t, h], [sx / 2, t, h], grey)
    for k, (cx, cy, hx, hy) in enumerate(spec.obstacles):
        _add_box(world, f"obstacle_{k}", [cx, cy, h], [hx, hy, h], [0.5, 0.35, 0.25, 1])
    lamp = world.add_body(name="light", mocap=True, pos=list(spec.light))
    lamp.add_light(name="stimulus", pos=[0, 0, 0], diffuse=[1, 0.95, 0.7], castshadow=False)
    s.add_material(name="glow", rgba=[1, 0.9, 0.4, 1], emission=1.0)
    marker = {"contype": 0, "conaffinity": 0, "group": _MARKER_GROUP}
    lamp.add_geom(
        name="light_bulb",
        type=mujoco.mjtGeom.mjGEOM_SPHERE,
        size=[LIGHT_RADIUS, 0, 0],
        material="glow",
        **marker,
    )
    world.add_geom(
        name="goal",
        type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        size=[spec.goal_radius, 0.001, 0],
        pos=[spec.goal[0], spec.goal[1], 0.001],
        rgba=[0.2, 0.8, 0.3, 0.5],
        **marker,
    )
    model = s.compile()
    return _index(model, spec)


def _index(model: mujoco.MjModel, spec: SceneSpec) -> Scene:
    def gid(name: str) -> int:
        return int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name))

    trunk = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, ROOT_BODY)
    lamp = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "light")
    feet = tuple(gid(f) for f in FEET)
    walls = frozenset(i for i in range(model.ngeom) if model.geom_group[i] == OCCLUDER_GROUP) - {gid("floor")}
    robot_geoms = frozenset(i for i in range(model.ngeom) if model.body_rootid[model.geom_bodyid[i]] == trunk)
    ids = [*feet, gid("floor")]
    return Scene(
        model=model,
        spec=spec,
        trunk=trunk,
        head=mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "head"),
        feet=feet,
        floor=gid("floor"),
        light_mocap=int(model.body_mocapid[lamp]),
        walls=walls,
        robot_geoms=robot_geoms,
        nominal_mass=float(model.body_mass[trunk]),
        nominal_friction=model.geom_friction[ids].copy(),
    )
