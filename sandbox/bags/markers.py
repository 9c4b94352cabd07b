"""The scene as visualization_msgs markers, for a 3D view of the bag (Foxglove, RViz).

`scene_markers` gives one MarkerArray: the workspace outline, each obstacle and wall, the goal
disc (frame map), the base footprint (base_link) and the person's body (human_1); `stick_marker`
the stick as a box in object_center. Markers in a body's frame are `frame_locked`, so they move
with /tf; all live forever (lifetime 0) and are republished every second under the same ids.
"""

from __future__ import annotations

import functools
import math
from typing import Any

import numpy as np

from sandbox.bags import layout
from scenes.model import Scene

GREY, RED, GREEN, BLUE, ORANGE, BROWN = (
    (0.6, 0.6, 0.6, 1.0),
    (0.85, 0.25, 0.2, 1.0),
    (0.2, 0.75, 0.3, 0.5),
    (0.25, 0.45, 0.9, 0.8),
    (0.95, 0.6, 0.2, 0.8),
    (0.55, 0.35, 0.15, 1.0),
)
HEIGHT = 0.5  # m, drawn height of obstacles and walls
BASE_HEIGHT, PERSON_HEIGHT = 0.3, 1.7  # m


def _marker(ts: Any, ns: int, frame: str, name: str, ident: int, kind: int, **kw: Any) -> Any:
    """A Marker with every field filled (CDR needs them all); `kw` sets pose, scale, color..."""
    T = ts.types
    stamp = T["builtin_interfaces/msg/Time"](sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)
    x, y, yaw, z = kw.get("pose", (0.0, 0.0, 0.0, 0.0))
    qx, qy, qz, qw = layout.yaw_quaternion(yaw)
    sx, sy, sz = kw.get("scale", (1.0, 1.0, 1.0))
    r, g, b, a = kw.get("color", GREY)
    points = [T["geometry_msgs/msg/Point"](x=px, y=py, z=0.0) for px, py in kw.get("points", ())]
    return T["visualization_msgs/msg/Marker"](
        header=T["std_msgs/msg/Header"](stamp=stamp, frame_id=frame),
        ns=name,
        id=ident,
        type=kind,
        action=0,
        pose=T["geometry_msgs/msg/Pose"](
            position=T["geometry_msgs/msg/Point"](x=x, y=y, z=z),
            orientation=T["geometry_msgs/msg/Quaternion"](x=qx, y=qy, z=qz, w=qw),
        ),
        scale=T["geometry_msgs/msg/Vector3"](x=sx, y=sy, z=sz),
        color=T["std_msgs/msg/ColorRGBA"](r=r, g=g, b=b, a=a),
        lifetime=T["builtin_interfaces/msg/Duration"](sec=0, nanosec=0),
        frame_locked=frame != layout.MAP,
        points=points,
        colors=[],
        texture_resource="",
        texture=T["sensor_msgs/msg/CompressedImage"](
            header=T["std_msgs/msg/Header"](stamp=stamp, frame_id=""),
            format="",
            data=np.zeros(0, dtype=np.uint8),
        ),
        uv_coordinates=[],
        text=kw.get("text", ""),
        mesh_resource="",
        mesh_file=T["visualization_msgs/msg/MeshFile"](
            filename="", data=np.zeros(0, dtype=np.uint8)
        ),
        mesh_use_embedded_materials=False,
    )


def scene_markers(ts: Any, scene: Scene, meta: dict[str, Any], ns: int) -> Any:
    """The MarkerArray of the scene and the two bodies (see the module docstring)."""
    M = ts.types["visualization_msgs/msg/Marker"]
    got = meta.get("world")
    world: dict[str, Any] = got if isinstance(got, dict) else {}
    ws = scene.workspace
    corners = [
        (ws.x_min, ws.y_min),
        (ws.x_max, ws.y_min),
        (ws.x_max, ws.y_max),
        (ws.x_min, ws.y_max),
        (ws.x_min, ws.y_min),
    ]
    out = [
        _marker(
            ts, ns, layout.MAP, "workspace", 0, M.LINE_STRIP, points=corners, scale=(0.02, 0.0, 0.0)
        )
    ]
    for k, o in enumerate(scene.obstacles):
        cx, cy = o.centre
        obstacle = functools.partial(_marker, ts, ns, layout.MAP, "obstacles", k, color=RED)
        if o.kind == "circle":
            d = 2 * o.radius
            out.append(obstacle(M.CYLINDER, pose=(cx, cy, 0.0, HEIGHT / 2), scale=(d, d, HEIGHT)))
        elif o.kind == "box":
            pose, size = (cx, cy, o.angle, HEIGHT / 2), (o.size[0], o.size[1], HEIGHT)
            out.append(obstacle(M.CUBE, pose=pose, scale=size))
        else:
            outline = [*o.outline(), o.outline()[0]]
            out.append(obstacle(M.LINE_STRIP, points=outline, scale=(0.03, 0.0, 0.0)))
    for k, w in enumerate(scene.walls):
        (ax, ay), (bx, by) = w.a, w.b
        length, yaw = math.hypot(bx - ax, by - ay), math.atan2(by - ay, bx - ax)
        out.append(
            _marker(
                ts,
                ns,
                layout.MAP,
                "walls",
                k,
                M.CUBE,
                color=GREY,
                pose=((ax + bx) / 2, (ay + by) / 2, yaw, HEIGHT / 2),
                scale=(length, w.thickness, HEIGHT),
            )
        )
    gx, gy = scene.goal
    out.append(
        _marker(
            ts,
            ns,
            layout.MAP,
            "goal",
            0,
            M.CYLINDER,
            color=GREEN,
            pose=(gx, gy, 0.0, 0.005),
            scale=(2 * scene.goal_radius, 2 * scene.goal_radius, 0.01),
        )
    )
    size = world.get("base_size", (0.34, 0.33))
    off = world.get("robot_footprint_offset", (0.0, 0.0))
    out.append(
        _marker(
            ts,
            ns,
            layout.BASE,
            "robot",
            0,
            M.CUBE,
            color=BLUE,
            pose=(float(off[0]), float(off[1]), 0.0, BASE_HEIGHT / 2),
            scale=(float(size[0]), float(size[1]), BASE_HEIGHT),
        )
    )
    radius = float(world.get("person_radius", 0.2))
    out.append(
        _marker(
            ts,
            ns,
            layout.HUMAN,
            "person",
            0,
            M.CYLINDER,
            color=ORANGE,
            pose=(0.0, 0.0, 0.0, PERSON_HEIGHT / 2),
            scale=(2 * radius, 2 * radius, PERSON_HEIGHT),
        )
    )
    return ts.types["visualization_msgs/msg/MarkerArray"](markers=out)


def stick_marker(ts: Any, scene: Scene, ns: int) -> Any:
    """The stick: a box along the object frame's y axis, `stick_length` long."""
    M = ts.types["visualization_msgs/msg/Marker"]
    return _marker(
        ts,
        ns,
        layout.OBJECT,
        "stick",
        0,
        M.CUBE,
        color=BROWN,
        pose=(0.0, 0.0, 0.0, scene.lift_height),
        scale=(0.03, scene.stick_length, 0.03),
    )
