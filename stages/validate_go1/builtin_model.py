"""A built-in Unitree Go1 MJCF, written by the project, for machines without MuJoCo Menagerie.

It carries Menagerie's ``unitree_go1/go1.xml`` parameters exactly: body offsets, inertials (mass, centre
of mass, principal inertia and its frame), joint axes, ranges, damping, armature and friction loss, the
position actuators (kp 100, force limits 23.7 / 35.55 N m), the contact options (elliptic cones,
impratio 100) and the primitive collision geometry (box and cylinders for the trunk, cylinders at the
hips, capsules on the links, soft foot spheres). Only the visual meshes are left out: the collision
shapes double as visuals (group 1, coloured). ``tests/stages/validate_go1/test_model.py`` holds this
model against Menagerie's.
"""

from __future__ import annotations

from stages.validate_go1.go1_constants import HIP_OFFSETS, LEGS

__all__ = ["builtin_go1_xml"]

_TRUNK_INERTIAL = (
    'pos="0.0223 0.002 -0.0005" quat="-0.00342088 0.705204 0.000106698 0.708996" mass="5.204" '
    'diaginertia="0.0716565 0.0630105 0.0168101"'
)
_HIP_QUAT = {
    "FR": "0.507341 0.514169 0.495027 0.482891",
    "FL": "0.482891 0.495027 0.514169 0.507341",
    "RR": "0.495027 0.482891 0.507341 0.514169",
    "RL": "0.514169 0.507341 0.482891 0.495027",
}
_THIGH_QUAT = {"R": "0.65243 -0.0272313 0.0775126 0.753383", "L": "0.753383 0.0775126 -0.0272313 0.65243"}
_CALF_INERTIAL = (
    'pos="0.00429862 0.000976676 -0.146197" quat="0.691246 0.00357467 0.00511118 0.722592" '
    'mass="0.195862" diaginertia="0.00149767 0.00148468 3.58427e-05"'
)

_HEAD = """<mujoco model="go1_builtin">
  <compiler angle="radian" autolimits="true"/>
  <option cone="elliptic" impratio="100"/>
  <default>
    <default class="go1">
      <geom friction="0.6" margin="0.001" condim="1"/>
      <joint axis="0 1 0" damping="2" armature="0.01" frictionloss="0.2"/>
      <position kp="100" forcerange="-23.7 23.7"/>
      <default class="abduction">
        <joint axis="1 0 0" damping="1" range="-0.863 0.863"/>
        <position ctrlrange="-0.863 0.863"/>
      </default>
      <default class="hip">
        <joint range="-0.686 4.501"/>
        <position ctrlrange="-0.686 4.501"/>
      </default>
      <default class="knee">
        <joint range="-2.818 -0.888"/>
        <position forcerange="-35.55 35.55" ctrlrange="-2.818 -0.888"/>
      </default>
      <default class="collision">
        <geom group="1" type="capsule" rgba="0.15 0.15 0.17 1"/>
        <default class="foot">
          <geom type="sphere" size="0.023" pos="0 0 -0.213" priority="1" solimp="0.015 1 0.031" condim="6"
            friction="0.8 0.02 0.01" rgba="0.3 0.3 0.3 1"/>
        </default>
      </default>
    </default>
  </default>
  <worldbody>
    <body name="trunk" pos="0 0 0.445" childclass="go1">
      <camera name="tracking" mode="trackcom" pos="0 -1 0.8" xyaxes="1 0 0 0 1 1"/>
      <site name="head" pos="0.3 0 0" rgba="1 0 0 1" size="0.02" group="5"/>
      <inertial {trunk}/>
      <freejoint/>
      <geom class="collision" size="0.125 0.04 0.057" type="box" rgba="0.8 0.8 0.8 1"/>
      <geom class="collision" quat="1 0 1 0" pos="0 -0.04 0" size="0.058 0.125" type="cylinder"
        rgba="0.8 0.8 0.8 1"/>
      <geom class="collision" quat="1 0 1 0" pos="0 +0.04 0" size="0.058 0.125" type="cylinder"
        rgba="0.8 0.8 0.8 1"/>
      <geom class="collision" pos="0.25 0 0" size="0.005 0.06 0.05" type="box"/>
      <geom class="collision" pos="0.25 0.06 -0.01" size="0.009 0.035"/>
      <geom class="collision" pos="0.25 -0.06 -0.01" size="0.009 0.035"/>
      <geom class="collision" pos="0.25 0 -0.05" size="0.01 0.06" quat="1 1 0 0"/>
      <geom class="collision" pos="0.255 0 0.0355" size="0.021 0.052" quat="1 1 0 0"/>
      <site name="imu" pos="0 0 0"/>
"""

_LEG = """      <body name="{leg}_hip" pos="{hx:g} {hy:g} 0">
        <inertial pos="{ix:g} {iy:g} -8.865e-05" quat="{hq}" mass="0.68"
          diaginertia="0.000734064 0.000468438 0.000398719"/>
        <joint class="abduction" name="{leg}_hip_joint"/>
        <geom class="collision" size="0.046 0.02" pos="0 {s1:g} 0" quat="1 1 0 0" type="cylinder"/>
        <geom class="collision" size="0.031 0.02" pos="0 {s2:g} 0" quat="1 1 0 0" type="cylinder"/>
{rear}        <body name="{leg}_thigh" pos="0 {ty:g} 0">
          <inertial pos="-0.00304722 {tiy:g} -0.0305004" quat="{tq}" mass="1.009"
            diaginertia="0.00478717 0.00460903 0.000709268"/>
          <joint class="hip" name="{leg}_thigh_joint"/>
          <geom class="collision" size="0.015" fromto="-0.02 0 0 -0.02 0 -0.16"/>
          <geom class="collision" size="0.015" fromto="0 0 0 -0.02 0 -0.1"/>
          <geom class="collision" size="0.015" fromto="-0.02 0 -0.16 0 0 -0.2"/>
          <body name="{leg}_calf" pos="0 0 -0.213">
            <inertial {calf}/>
            <joint class="knee" name="{leg}_calf_joint"/>
            <geom class="collision" size="0.01" fromto="0 0 0 0.02 0 -0.13"/>
            <geom class="collision" size="0.01" fromto="0.02 0 -0.13 0 0 -0.2"/>
            <geom name="{leg}" class="foot"/>
            <site name="{leg}" pos="0 0 -0.213" type="sphere" size="0.023" group="5"/>
          </body>
        </body>
      </body>
"""

# Menagerie's hip_left3 / hip_right3: a third hip cylinder, on the rear legs only.
_REAR_HIP = '        <geom class="collision" size="0.046 0.02" quat="1 1 0 0" type="cylinder"/>\n'

_TAIL = """    </body>
  </worldbody>
  <actuator>
{actuators}  </actuator>
  <keyframe>
    <key name="home" qpos="0 0 0.27 1 0 0 0 0 0.9 -1.8 0 0.9 -1.8 0 0.9 -1.8 0 0.9 -1.8"
      ctrl="0 0.9 -1.8 0 0.9 -1.8 0 0.9 -1.8 0 0.9 -1.8"/>
  </keyframe>
</mujoco>
"""


def _leg_xml(index: int, leg: str) -> str:
    side = 1.0 if leg.endswith("L") else -1.0  # left legs are at +y
    front = leg.startswith("F")
    hx, hy, _ = HIP_OFFSETS[index]
    return _LEG.format(
        leg=leg,
        hx=hx,
        hy=hy,
        ix=-0.0049166 if front else 0.0049166,
        iy=-0.00762615 * side,
        hq=_HIP_QUAT[leg],
        s1=0.045 * side,
        s2=0.065 * side,
        rear="" if front else _REAR_HIP,
        ty=0.08 * side,
        tiy=-0.019315 * side,
        tq=_THIGH_QUAT[leg[1]],
        calf=_CALF_INERTIAL,
    )


def builtin_go1_xml() -> str:
    """The built-in Go1 MJCF text (robot only: no floor, no lights), compiling on its own."""
    legs = "".join(_leg_xml(i, leg) for i, leg in enumerate(LEGS))
    actuators = "".join(
        f'    <position class="{cls}" name="{leg}_{part}" joint="{leg}_{part}_joint"/>\n'
        for leg in LEGS
        for part, cls in (("hip", "abduction"), ("thigh", "hip"), ("calf", "knee"))
    )
    return _HEAD.format(trunk=_TRUNK_INERTIAL) + legs + _TAIL.format(actuators=actuators)
