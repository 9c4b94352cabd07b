"""`main.py scenes [SCENE ...]`: list the scenes and their start configurations, or check the
scene files given by name or path (exit code 2 and one line per broken file)."""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any

HELP = "list the scenes and their start configurations, or check scene files"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """`SCENE ...` and `--json`."""
    p.add_argument(
        "scenes",
        nargs="*",
        metavar="SCENE",
        help="scene names or paths to .toml files (default: every scene in scenes/)",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object per scene")


def describe(scene: Any) -> str:
    """A few lines about a scene: its floor, obstacles, goal and starts."""
    ws = scene.workspace
    lines = [f"{scene.name}: {scene.description}"]
    lines.append(
        f"  workspace x [{ws.x_min:g}, {ws.x_max:g}] y [{ws.y_min:g}, {ws.y_max:g}] m"
        f"{' walled' if ws.walls else ' (floor marking)'}; goal ({scene.goal[0]:g}, "
        f"{scene.goal[1]:g}) r {scene.goal_radius:g} m; stick {scene.stick_length:g} m"
    )
    lo, hi = (math.degrees(a) for a in scene.wrist_yaw_limits)
    wx, wy = scene.wrist_xy
    lines.append(
        f"  robot wrist at ({wx:g}, {wy:g}) m in the base frame, yaw {lo:.1f} to {hi:.1f} deg"
    )
    for ob in scene.obstacles:
        size = {"box": f"{ob.size[0]:g} x {ob.size[1]:g} m", "circle": f"r {ob.radius:g} m"}
        shape = size.get(ob.kind, f"{len(ob.vertices)} vertices")
        lines.append(f"  {ob.kind:7s} at ({ob.centre[0]:g}, {ob.centre[1]:g}), {shape}")
    for st in scene.starts:
        x, y, th = st.tf_map_robot
        pose = f"robot ({x:.2f}, {y:.2f}, {th:.2f} rad)"
        lines.append(f"  start {st.name:8s} {pose}  {st.description}".rstrip())
    return "\n".join(lines)


def as_json(scene: Any) -> dict[str, Any]:
    """A scene's name, source, description and start names."""
    return {
        "name": scene.name,
        "source": scene.source,
        "description": scene.description,
        "obstacles": len(scene.obstacles),
        "starts": list(scene.start_names),
    }


def run(args: argparse.Namespace) -> int:
    """Print each scene; a scene that does not load is one `error:` line, and the exit code 2."""
    from scenes.loader import SceneError, load_scene, scene_names

    broken = 0
    for i, name in enumerate(args.scenes or scene_names()):
        try:
            scene = load_scene(name)
        except SceneError as exc:
            for line in str(exc).splitlines():  # every mistake of the file, one per line
                print(f"error: {line}", file=sys.stderr)
            broken += 1
            continue
        if args.json:
            print(json.dumps(as_json(scene)))
        else:
            print(("\n" if i else "") + describe(scene))
    return 2 if broken else 0
