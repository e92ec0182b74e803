"""A rendered-camera light sensor (``--sensor camera``): MuJoCo's offscreen renderer from the Go1's head,
with the light found in the image.

Each reading renders one frame (colour and depth in one pass, ``mjr_render`` then ``mjr_readPixels``)
from a level camera at the trunk's ``head`` site looking along the trunk's heading. Its horizontal field
of view is the one training uses (``ViewSpec.half_angle_deg``, DeFINE's 60-degree vertical view on a 16:9
screen by default), the image ``width`` by ``width * 9 / 16`` pixels, with the vertical view that aspect
gives. The frame shows what a camera would: the floor, the walls, the boxes, and the light's glowing bulb
when it is lit (with its own light on the walls). The goal disc, drawn for people watching, is not in the
robot's image, nor are the robot's own links.

Finding the light: a pixel is the bulb's when it is saturated warm white (red and green at least
``bright`` of 255, blue at least ``blue_min``: the emissive bulb renders at about (255, 255, 190-200),
while lit walls and the floor stay below that). The blob is the 8-connected set of such pixels around the
brightest one. Its bearing is from its centroid's column through the pinhole model,
``tan(bearing) = -(u - W / 2) / (W / 2) * tan(half angle)``; its range from the depth buffer: the nearest
blob depth (the bulb's front) plus the bulb's radius, along the view axis, over ``cos(bearing)`` for the
horizontal range. Its room-frame estimate is from the head, as the geometric sensor's. Nothing is found:
no reading (``visible`` False), as when the light is dark, behind a wall or outside the view. Beyond
``ViewSpec.max_range_m`` a blob does not count either.

Rendering needs an OpenGL context without a display: EGL (``MUJOCO_GL=egl``, Debian's ``libegl1`` and
``libegl-mesa0``, software rendering through Mesa when there is no GPU) or OSMesa (``MUJOCO_GL=osmesa``,
``libosmesa6``). With ``MUJOCO_GL`` unset, EGL is tried, then OSMesa.

:class:`CameraSensor` keeps, over its readings, its cost (wall milliseconds per reading) and its agreement
with the geometric sensor (:class:`~stages.validate_go1.sensing.LightSensor` without noise, same view,
same state): how often both, only one, or neither detect the light, and the bearing and range errors when
both do (:class:`CameraStats`).
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np

from stages.common.nav.observation import ViewSpec
from stages.validate_go1.config import SENSORS
from stages.validate_go1.errors import Go1ConfigError
from stages.validate_go1.scene import LIGHT_RADIUS, OCCLUDER_GROUP, Scene
from stages.validate_go1.sensing import HeadSensor, LightReading, LightSensor, reading_at

__all__ = [
    "SENSORS",
    "CameraSensor",
    "CameraSpec",
    "CameraStats",
    "camera_summary",
    "gl_context",
    "make_sensor",
]

_SEEN_GROUPS = (OCCLUDER_GROUP, 4)  # walls, boxes and floor; the light's bulb (the marker group)
_ASPECT = 9 / 16


def gl_context(width: int, height: int) -> Any:
    """A current headless OpenGL context (module doc); ``Go1ConfigError`` naming the fix if none works."""
    wanted = os.environ.get("MUJOCO_GL", "").lower().strip()
    backends = [wanted] if wanted in ("egl", "osmesa") else ["egl", "osmesa"]
    errors = []
    for name in backends:
        try:
            if name == "egl":
                from mujoco.egl import GLContext  # noqa: PLC0415 - loads libEGL only when a camera is used
            else:
                from mujoco.osmesa import GLContext  # noqa: PLC0415
            context = GLContext(width, height)
            context.make_current()
            return context
        except Exception as err:  # any failure to load a backend means: try the next
            errors.append(f"{name}: {str(err).splitlines()[0] if str(err) else type(err).__name__}")
    raise Go1ConfigError(
        f"--sensor camera: no headless OpenGL ({'; '.join(errors)}); install Debian's libegl1 and "
        "libegl-mesa0 (or libosmesa6 with MUJOCO_GL=osmesa)"
    )


@dataclass(frozen=True)
class CameraSpec:
    """The head camera's image and the bulb's colour test (module doc)."""

    width: int = 320  # px; the height is width * 9 / 16
    bright: int = 250  # red and green at least this (of 255)
    blue_min: int = 150  # and blue at least this: saturated warm white

    def __post_init__(self) -> None:
        if not (32 <= self.width <= 1920 and 0 < self.blue_min <= self.bright <= 255):
            msg = f"camera: width {self.width} must be 32-1920 px, 0 < blue_min <= bright <= 255"
            raise Go1ConfigError(msg)

    @property
    def height(self) -> int:
        return max(8, round(self.width * _ASPECT))


@dataclass
class CameraStats:
    """A camera sensor's cost and its agreement with the geometric sensor (module doc)."""

    readings: int = 0
    wall_s: float = 0.0
    both: int = 0
    camera_only: int = 0
    geometric_only: int = 0
    neither: int = 0
    bearing_err: list[float] = field(default_factory=list)  # rad, camera - geometric, when both see it
    range_err: list[float] = field(default_factory=list)  # m

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: counts, milliseconds per reading, mean absolute errors."""
        agree = self.both + self.neither
        return {
            "readings": self.readings,
            "ms_per_reading": round(1000 * self.wall_s / self.readings, 3) if self.readings else 0.0,
            "both": self.both,
            "camera_only": self.camera_only,
            "geometric_only": self.geometric_only,
            "neither": self.neither,
            "detection_agreement": round(agree / self.readings, 4) if self.readings else 0.0,
            "bearing_abs_err_deg": round(math.degrees(float(np.mean(np.abs(self.bearing_err)))), 3)
            if self.bearing_err
            else None,
            "range_abs_err_m": round(float(np.mean(np.abs(self.range_err))), 4) if self.range_err else None,
        }


class CameraSensor(HeadSensor):
    """The rendered-camera light sensor (module doc); ``close()`` frees its OpenGL context."""

    def __init__(self, scene: Scene, view: ViewSpec | None = None, spec: CameraSpec | None = None) -> None:
        self.scene, self.view, self.spec = scene, view or ViewSpec(), spec or CameraSpec()
        if self.view.half_angle_deg >= 80.0:
            msg = (
                f"--sensor camera: a half angle of {self.view.half_angle_deg} deg is too wide for one camera"
            )
            raise Go1ConfigError(msg)
        self.geometric = LightSensor(scene, np.random.default_rng(0), self.view, 0.0, 0.0)
        self.stats = CameraStats()
        model = scene.model
        w, h = self.spec.width, self.spec.height
        model.vis.quality.offsamples = 0  # no multisampling: a bulb pixel is either covered or not
        model.vis.global_.offwidth = max(model.vis.global_.offwidth, w)
        model.vis.global_.offheight = max(model.vis.global_.offheight, h)
        self._tan_half = math.tan(math.radians(self.view.half_angle_deg))
        self._fovy = 2.0 * math.degrees(math.atan(self._tan_half * h / w))
        self._context = gl_context(w, h)
        self._mjr = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_100)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._mjr)
        self._mjr.readDepthMap = mujoco.mjtDepthMap.mjDEPTH_ZEROFAR
        self._scene = mujoco.MjvScene(model, maxgeom=model.ngeom + 10)
        for flag in (mujoco.mjtRndFlag.mjRND_SHADOW, mujoco.mjtRndFlag.mjRND_REFLECTION,
                     mujoco.mjtRndFlag.mjRND_SKYBOX):  # fmt: skip
            self._scene.flags[flag] = 0
        self._option = mujoco.MjvOption()
        self._option.geomgroup[:] = 0
        for g in _SEEN_GROUPS:
            self._option.geomgroup[g] = 1
        self._camera = mujoco.MjvCamera()
        self._camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        self._rect = mujoco.MjrRect(0, 0, w, h)
        self._rgb = np.empty((h, w, 3), dtype=np.uint8)
        self._depth = np.empty((h, w), dtype=np.float32)
        self._goal = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "goal")
        self._bulb = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "light_bulb")
        extent = model.stat.extent
        near, far = model.vis.map.znear * extent, model.vis.map.zfar * extent
        self._depth_coef = (0.5 * (far + near) / (far - near) - 0.5, far * near / (far - near))

    def close(self) -> None:
        self._mjr.free()
        self._context.free()

    def render(self, data: mujoco.MjData, yaw: float, *, lit: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """The head camera's frame: ``rgb (H, W, 3)`` uint8 (row 0 at the top) and depth ``(H, W)`` metres
        along the view axis."""
        model = self.scene.model
        self._context.make_current()
        model.vis.global_.fovy = self._fovy
        mujoco.mj_kinematics(model, data)  # the light's body where its mocap is now (the physics' next
        mujoco.mj_camlight(model, data)  # step recomputes both from the state: no effect on it)
        head = data.site_xpos[self.scene.head]
        cam = self._camera
        cam.lookat[:] = (head[0] + math.cos(yaw), head[1] + math.sin(yaw), head[2])
        cam.distance, cam.azimuth, cam.elevation = 1.0, math.degrees(yaw), 0.0
        mujoco.mjv_updateScene(model, data, self._option, None, cam, mujoco.mjtCatBit.mjCAT_ALL, self._scene)
        self._hide({self._goal} if lit else {self._goal, self._bulb})
        if not lit:  # the stimulus light is off: only the headlight lights the room
            for k in range(self._scene.nlight):
                light = self._scene.lights[k]
                if not light.headlight:
                    light.diffuse[:] = light.specular[:] = light.ambient[:] = 0.0
        mujoco.mjr_render(self._rect, self._scene, self._mjr)
        mujoco.mjr_readPixels(self._rgb, self._depth, self._rect, self._mjr)
        c, d = self._depth_coef
        depth = d / (self._depth[::-1].astype(np.float64) + c)
        return self._rgb[::-1], depth

    def _hide(self, ids: set[int]) -> None:
        """Hide the scene's geoms of these model geoms (the goal disc; the bulb when dark): zero size."""
        s = self._scene
        for k in range(s.ngeom):
            geom = s.geoms[k]
            if geom.objtype == mujoco.mjtObj.mjOBJ_GEOM and geom.objid in ids:
                geom.size[:] = 0.0

    def find(self, rgb: np.ndarray, depth: np.ndarray) -> tuple[float, float] | None:
        """``(bearing rad, horizontal range m)`` of the bulb's blob in a frame, or None (module doc)."""
        sp = self.spec
        r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
        mask = (r >= sp.bright) & (g >= sp.bright) & (b >= sp.blue_min)
        if not mask.any():
            return None
        blob = _blob(mask, rgb.astype(np.int32).sum(axis=-1))
        rows, cols = np.nonzero(blob)
        w = rgb.shape[1]
        u = float(cols.mean()) + 0.5
        bearing = math.atan(-(u - w / 2) / (w / 2) * self._tan_half)
        along = float(depth[rows, cols].min()) + LIGHT_RADIUS
        return bearing, along / math.cos(bearing)

    def sense(self, data: mujoco.MjData, yaw: float, *, lit: bool = True) -> LightReading:
        """A reading from one rendered frame (module doc), tallied in :attr:`stats`."""
        t0 = time.perf_counter()
        found = self.find(*self.render(data, yaw, lit=lit))
        view_max = self.view.max_range_m
        if found is not None and view_max is not None and found[1] > view_max:
            found = None
        reading = LightReading(False) if found is None else reading_at(self.geometric.head(data), yaw, *found)
        self.stats.wall_s += time.perf_counter() - t0
        self._tally(reading, self.geometric.truth(data, yaw, lit=lit))
        return reading

    def _tally(self, cam: LightReading, geo: LightReading) -> None:
        s = self.stats
        s.readings += 1
        if cam.visible and geo.visible:
            s.both += 1
            s.bearing_err.append(
                math.atan2(math.sin(cam.bearing - geo.bearing), math.cos(cam.bearing - geo.bearing))
            )
            s.range_err.append(cam.range - geo.range)
        elif cam.visible:
            s.camera_only += 1
        elif geo.visible:
            s.geometric_only += 1
        else:
            s.neither += 1


def _blob(mask: np.ndarray, brightness: np.ndarray) -> np.ndarray:
    """The 8-connected component of ``mask`` holding its brightest pixel."""
    seed = np.unravel_index(int(np.argmax(np.where(mask, brightness, -1))), mask.shape)
    rows, cols = np.nonzero(mask)
    r0, r1, c0, c1 = rows.min(), rows.max() + 1, cols.min(), cols.max() + 1
    window = mask[r0:r1, c0:c1]
    blob = np.zeros_like(window)
    blob[seed[0] - r0, seed[1] - c0] = True
    while True:
        grown = blob.copy()
        grown[1:] |= blob[:-1]
        grown[:-1] |= blob[1:]
        grown[:, 1:] |= grown[:, :-1]
        grown[:, :-1] |= grown[:, 1:]
        grown &= window
        if np.array_equal(grown, blob):
            break
        blob = grown
    out = np.zeros_like(mask)
    out[r0:r1, c0:c1] = blob
    return out


def make_sensor(
    kind: str, scene: Scene, rng: np.random.Generator, view: ViewSpec | None = None
) -> LightSensor | CameraSensor:
    """The ``--sensor`` of an episode: ``geometric`` (noise from ``rng``) or ``camera`` (close it after)."""
    if kind == "camera":
        return CameraSensor(scene, view)
    if kind == "geometric":
        return LightSensor(scene, rng, view or ViewSpec())
    raise Go1ConfigError(f"--sensor {kind!r}: use one of {', '.join(SENSORS)}")


def camera_summary(per_episode: list[dict[str, Any]]) -> dict[str, Any]:
    """The camera's cost and agreement over episodes (each a :meth:`CameraStats.to_dict`): counts summed,
    milliseconds per reading and the mean absolute errors weighted by readings and joint detections."""
    readings = sum(e["readings"] for e in per_episode)
    both = sum(e["both"] for e in per_episode)
    counts = {k: sum(e[k] for e in per_episode) for k in ("both", "camera_only", "geometric_only", "neither")}

    def weighted(key: str, weight: str, total: int) -> float | None:
        pairs = [(e[key], e[weight]) for e in per_episode if e[key] is not None]
        return round(sum(v * w for v, w in pairs) / total, 4) if pairs and total else None

    return {
        "episodes": len(per_episode),
        "readings": readings,
        **counts,
        "ms_per_reading": weighted("ms_per_reading", "readings", readings),
        "detection_agreement": round((counts["both"] + counts["neither"]) / readings, 4)
        if readings
        else None,
        "bearing_abs_err_deg": weighted("bearing_abs_err_deg", "both", both),
        "range_abs_err_m": weighted("range_abs_err_m", "both", both),
    }
