"""Imports point one way (main → sandbox → agents → scenes) and heavy libraries stay in their
rooms. Each check imports every module of a group in a fresh interpreter and looks at
`sys.modules`; the module tree is walked, so new modules are covered without editing this file.
An AST pass also catches imports hidden inside functions."""

from __future__ import annotations

import ast
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PYGAME_ROOMS = ("sandbox/render.py", "sandbox/input.py", "sandbox/app.py", "sandbox/ui/")
PYMUNK_ROOMS = ("sandbox/world.py", "sandbox/world_read.py", "sandbox/sim_driver.py")
PAYLOAD_ALLOWED = {"numpy", "agents", "scenes"}
ROBOT_SIDE = "agents/stretch/"  # may import robot-side packages (stretch_body, ...) lazily
LAPTOP_SIDE = {"pygame", "pymunk", "scipy", "matplotlib", "sandbox"}

PROBE = """
import sys
forbidden = set(sys.argv[1].split(","))
result = {"ok": len(sys.argv) - 2}
for name in sys.argv[2:]:
    try:
        __import__(name)
    except Exception as exc:
        result = {"module": name, "error": f"{type(exc).__name__}: {exc}"}
        break
    bad = sorted(m for m in sys.modules if m.split(".")[0] in forbidden)
    if bad:
        result = {"module": name, "loaded": bad}
        break
print(repr(result))
"""


def rel(path: Path) -> str:
    return path.relative_to(ROOT).as_posix()


def files(*packages: str) -> list[Path]:
    out: list[Path] = []
    for package in packages:
        out += sorted(p for p in (ROOT / package).rglob("*.py") if "__pycache__" not in p.parts)
    return out


def module_name(path: Path) -> str:
    return rel(path).removesuffix(".py").removesuffix("/__init__").replace("/", ".")


def modules(*packages: str, exclude: tuple[str, ...] = ()) -> list[str]:
    """Importable module names under `packages`, minus files under the `exclude` prefixes."""
    return [module_name(p) for p in files(*packages) if not rel(p).startswith(exclude)]


def probe(forbidden: set[str], names: list[str]) -> dict:
    env = {**os.environ, "SDL_VIDEODRIVER": "dummy", "SDL_AUDIODRIVER": "dummy"}
    out = subprocess.run(
        [sys.executable, "-c", PROBE, ",".join(sorted(forbidden)), *names],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert out.returncode == 0, out.stderr
    return ast.literal_eval(out.stdout.strip().splitlines()[-1])


def assert_clean(forbidden: set[str], names: list[str]) -> None:
    result = probe(forbidden, names)
    assert "error" not in result, f"{result['module']} does not import: {result['error']}"
    assert "loaded" not in result, f"importing {result['module']} loads {result['loaded']}"
    assert result["ok"] == len(names)


def test_the_walk_finds_the_packages() -> None:
    names = modules("agents", "scenes", "sandbox")
    assert {"agents.runner", "agents.recording", "scenes.loader", "sandbox.cli"} <= set(names)


def test_the_probe_can_fail() -> None:
    result = probe({"json"}, ["agents.types", "agents.recording"])
    assert result["module"] == "agents.recording" and "json" in result["loaded"]
    assert "error" in probe(set(), ["agents.no_such_module"])


def test_scenes_load_only_numpy_and_the_standard_library() -> None:
    heavy = {"pygame", "pymunk", "scipy", "matplotlib", "sandbox", "agents"}
    assert_clean(heavy, modules("scenes"))


def test_agents_load_no_simulator_or_plotting() -> None:
    names = modules("agents", exclude=("agents/stretch/",))
    assert_clean(LAPTOP_SIDE, names)


def test_world_and_sim_driver_load_no_pygame() -> None:
    names = [module_name(ROOT / p) for p in PYMUNK_ROOMS if (ROOT / p).exists()]
    if not names:
        pytest.skip("sandbox/world.py is not there yet")
    assert_clean({"pygame"}, names)


def test_only_the_drawing_modules_load_pygame() -> None:
    names = ["main", *modules("scenes", "agents", "sandbox", exclude=PYGAME_ROOMS)]
    assert_clean({"pygame"}, names)


def imports_of(path: Path) -> set[str]:
    """Top-level names of every module `path` imports, at any depth (lazy imports included)."""
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
        if isinstance(node, ast.Import):
            out |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            out.add(node.module.split(".")[0])
    return out


def test_no_module_imports_outside_its_room() -> None:
    problems = []
    stdlib = set(sys.stdlib_module_names) | {"__future__"}
    for path in files("agents", "scenes", "sandbox") + [ROOT / "main.py"]:
        name, used = rel(path), imports_of(path)
        if "pygame" in used and not name.startswith(PYGAME_ROOMS):
            problems.append(f"{name} imports pygame")
        if "pymunk" in used and name not in PYMUNK_ROOMS:
            problems.append(f"{name} imports pymunk")
        if name.startswith(ROBOT_SIDE):
            problems += [f"{name} imports {m}" for m in sorted(used & LAPTOP_SIDE)]
        elif name.startswith(("agents/", "scenes/")):
            allowed = stdlib | PAYLOAD_ALLOWED
            if name.startswith("scenes/"):
                allowed -= {"agents"}
            problems += [f"{name} imports {m}" for m in sorted(used - allowed)]
    assert not problems, "\n".join(problems)
