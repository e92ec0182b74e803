"""ROS 2 message types for the rosbag2 form: standard types where they fit, the project's own where not.

The project's definitions live in ``schemas/msg/*.msg`` (package ``miracle_msgs``) and are shipped in the
bundle as a buildable ament package (``ros2/miracle_msgs``), so a ROS 2 workspace can ``colcon build`` them;
tools that read the bag's embedded definitions (rosbags, Foxglove) need nothing. Types are resolved against
ROS 2 Jazzy (rosbag2 storage version 9).
"""

from __future__ import annotations

from functools import cache
from importlib import resources

from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

__all__ = ["MSG_PACKAGE", "ROS_DISTRO", "ament_package_files", "msg_definitions", "typestore"]

MSG_PACKAGE = "miracle_msgs"
ROS_DISTRO = "jazzy"
#: package.xml needs a maintainer e-mail; this one reaches nobody (``miracle verify`` knows it).
PLACEHOLDER_EMAIL = "nobody@example.invalid"

_PACKAGE_XML = """<?xml version="1.0"?>
<package format="3">
  <name>{package}</name>
  <version>{version}</version>
  <description>Messages of the MIRACLE navigation dataset (its rosbag2 form).</description>
  <maintainer email="{email}">{maintainer}</maintainer>
  <license>MIT</license>
  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <depend>std_msgs</depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>
  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
"""

_CMAKELISTS = """cmake_minimum_required(VERSION 3.8)
project({package})
find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
rosidl_generate_interfaces(${{PROJECT_NAME}}
{files}
  DEPENDENCIES std_msgs
)
ament_package()
"""


@cache
def msg_definitions() -> dict[str, str]:
    """``{message name: .msg text}`` of the project's own types, from ``schemas/msg``."""
    root = resources.files("schemas") / "msg"
    return {
        entry.name.removesuffix(".msg"): entry.read_text(encoding="utf-8")
        for entry in sorted(root.iterdir(), key=lambda e: e.name)
        if entry.name.endswith(".msg")
    }


@cache
def typestore() -> Typestore:
    """ROS 2 Jazzy's standard types plus ``miracle_msgs/msg/*`` (do not mutate: it is shared)."""
    store = get_typestore(Stores.ROS2_JAZZY)
    for name, text in msg_definitions().items():
        store.register(get_types_from_msg(text, f"{MSG_PACKAGE}/msg/{name}"))
    return store


def ament_package_files(version: str, maintainer: str) -> dict[str, str]:
    """``{relative path: text}`` of a buildable ament package holding the project's messages."""
    names = list(msg_definitions())
    files = {
        "package.xml": _PACKAGE_XML.format(
            package=MSG_PACKAGE, version=version, maintainer=maintainer, email=PLACEHOLDER_EMAIL
        ),
        "CMakeLists.txt": _CMAKELISTS.format(
            package=MSG_PACKAGE, files="\n".join(f'  "msg/{n}.msg"' for n in names)
        ),
    }
    files.update({f"msg/{n}.msg": text for n, text in msg_definitions().items()})
    return files
