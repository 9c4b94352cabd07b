"""The Stretch driver against the fake stretch_body robot: recorded signatures, startup
failures, the full runner with IC-MPC, every injected fault, the runstop torque rule, release
on every exit path, dry runs, the console and the `robot` command."""

from __future__ import annotations

import ast
import importlib.util
import inspect
import io
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from agents.registry import AGENTS
from agents.spec import TrialSpec
from agents.stretch.console import Console
from agents.stretch.driver import StretchError
from agents.stretch.fake import (
    FakeBase,
    FakeEndOfArm,
    FakeJoint,
    FakePimu,
    FakeRobot,
    FakeStepper,
    FakeWristYaw,
)
from agents.stretch.session import build_robot_session
from agents.types import STOP

DATA = json.loads((Path(__file__).parent / "data/stretch_body_0_7_31_signatures.json").read_text())
FAKES = {
    "Robot": FakeRobot,
    "Base": FakeBase,
    "PrismaticJoint": FakeJoint,
    "StepperBase": FakeStepper,
    "EndOfArm": FakeEndOfArm,
    "DynamixelXChain": FakeEndOfArm,
    "DynamixelHelloXL430": FakeWristYaw,
    "PimuBase": FakePimu,
    "Device": FakeRobot,
}
ROBOT = "icmpc" if "icmpc" in AGENTS else "straight"
SEP = 0.3153


# -- the recorded API ---------------------------------------------------------------------------
def _params(fn: ast.FunctionDef) -> list[list[str | None]]:
    a = fn.args
    pos = a.posonlyargs + a.args
    defaults = [None] * (len(pos) - len(a.defaults)) + [ast.unparse(d) for d in a.defaults]
    out: list[list[str | None]] = [[p.arg, d] for p, d in zip(pos, defaults, strict=True)]
    if a.vararg:
        out.append(["*" + a.vararg.arg, None])
    for p, d in zip(a.kwonlyargs, a.kw_defaults, strict=True):
        out.append([p.arg, None if d is None else ast.unparse(d)])
    if a.kwarg:
        out.append(["**" + a.kwarg.arg, None])
    return out


def read_source_api(pkg: Path) -> dict:
    """Method parameters, status keys and attributes of stretch_body's source, per DATA["spec"]."""
    classes: dict[tuple[str, str], ast.ClassDef] = {}

    def cls(file: str, name: str) -> ast.ClassDef:
        if (file, name) not in classes:
            tree = ast.parse((pkg / file).read_text(encoding="utf-8"))
            found = [n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == name]
            assert found, f"{file}: no class {name}"
            classes[file, name] = found[0]
        return classes[file, name]

    out: dict = {"methods": {}, "status_keys": {}, "attributes": {}}
    for e in DATA["spec"]["methods"]:
        fns = {n.name: n for n in cls(e["file"], e["class"]).body if isinstance(n, ast.FunctionDef)}
        for n in e["names"]:
            out["methods"][f"{e['class']}.{n}"] = _params(fns[n]) if n in fns else None
    for e in DATA["spec"]["status_keys"]:
        keys: set = set()
        for node in ast.walk(cls(e["file"], e["class"])):
            is_dict = isinstance(node, ast.Assign) and isinstance(node.value, ast.Dict)
            if is_dict and any(
                isinstance(t, ast.Attribute) and t.attr == "status" for t in node.targets
            ):
                keys |= {k.value for k in node.value.keys if isinstance(k, ast.Constant)}
        out["status_keys"][e["class"]] = sorted(k for k in e["names"] if k in keys)
    for e in DATA["spec"]["attributes"]:
        assigned = [n for n in ast.walk(cls(e["file"], e["class"])) if isinstance(n, ast.Assign)]
        flat = [x for n in assigned for t in n.targets for x in getattr(t, "elts", [t])]
        targets = [t for t in flat if isinstance(t, ast.Attribute)]
        names = {t.attr for t in targets if isinstance(t.value, ast.Name) and t.value.id == "self"}
        out["attributes"][e["class"]] = sorted(n for n in e["names"] if n in names)
    return out


def test_the_recording_covers_every_method_the_driver_uses():
    for name, params in DATA["methods"].items():
        assert params is not None, f"{name} is missing from stretch_body {DATA['version']}"
    files = ("agents/stretch/driver.py", "agents/stretch/startup.py")
    used = {s for f in files for s in Path(f).read_text().split(".")}
    for method in ("startup", "push_command", "set_velocity", "move_to", "disable_torque"):
        assert any(s.startswith(method) for s in used)


def test_installed_stretch_body_matches_the_recording():
    spec = importlib.util.find_spec("stretch_body")
    if spec is None or not spec.submodule_search_locations:
        pytest.skip("stretch_body is not installed (the [robot] extra)")
    api = read_source_api(Path(next(iter(spec.submodule_search_locations))))
    assert api == {k: DATA[k] for k in ("methods", "status_keys", "attributes")}


def _fake_instances() -> dict[str, object]:
    r = FakeRobot()
    return {
        "Robot": r,
        "Base": r.base,
        "PrismaticJoint": r.lift,
        "StepperBase": r.lift.motor,
        "EndOfArm": r.end_of_arm,
        "DynamixelXChain": r.end_of_arm,
        "DynamixelHelloXL430": r.end_of_arm.get_joint("wrist_yaw"),
        "PimuBase": r.pimu,
        "Device": r,
    }


def test_the_fake_robot_has_the_recorded_signatures_status_keys_and_attributes():
    for name, params in DATA["methods"].items():
        cls_name, method = name.split(".")
        sig = inspect.signature(getattr(FAKES[cls_name], method))
        got = [
            [p.name, None if p.default is p.empty else repr(p.default)]
            for p in sig.parameters.values()
        ]
        assert got == params, name
    inst = _fake_instances()
    for cls_name, keys in DATA["status_keys"].items():
        assert set(keys) <= set(inst[cls_name].status), cls_name  # type: ignore[attr-defined]
    for cls_name, names in DATA["attributes"].items():
        assert all(hasattr(inst[cls_name], n) for n in names), cls_name


def test_agents_import_without_hardware_libraries():
    code = (
        "import sys, agents.stretch.driver, agents.stretch.session, agents.stretch.console; "
        "print(sorted(m for m in ('stretch_body', 'natnet', 'pygame', 'pymunk') "
        "if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


# -- startup --------------------------------------------------------------------------------
def session(**kw):
    kw.setdefault("out", None)
    return build_robot_session(TrialSpec(driver="fake", robot=ROBOT, **kw))


@pytest.mark.parametrize(
    ("setup", "message"),
    [
        (lambda r: setattr(r, "startup_ok", False), "Robot.startup\\(\\) returned False"),
        (lambda r: r.broken.add("lift"), "returned False"),
        (lambda r: setattr(r, "homed", False), "not homed; run stretch_robot_home.py"),
    ],
)
def test_startup_failures_are_clear_and_release_the_robot(setup, message):
    s = session(max_time=2.0)
    setup(s.lab.robot)
    with pytest.raises(StretchError, match=message):
        s.runner.run()
    assert s.lab.robot.stopped


def test_an_invalid_device_is_named():
    s = session(max_time=2.0)
    robot = s.lab.robot
    real_startup = robot.startup
    robot.startup = lambda: (real_startup(), setattr(robot.arm.motor, "hw_valid", False))[0]  # type: ignore[method-assign]
    with pytest.raises(StretchError, match="device not valid: arm"):
        s.runner.run()
    assert robot.stopped


# -- the full loop --------------------------------------------------------------------------
def run_ticks(s):
    ticks = []
    result = s.runner.run(on_tick=ticks.append)
    return result, ticks


def test_icmpc_on_the_fake_robot_stays_in_limits_reaches_the_goal_and_stops_the_robot(tmp_path):
    s = session(max_time=60.0, out=str(tmp_path))
    result, ticks = run_ticks(s)
    assert result.outcome.kind == "goal"
    prev = STOP
    for t in ticks[:-1]:
        c = t.robot_cmd
        assert 0.0 <= c.v <= 0.3 and abs(c.omega) <= 1.0
        assert max(abs(c.v - 0.5 * SEP * c.omega), abs(c.v + 0.5 * SEP * c.omega)) <= 0.3 + 1e-9
        if any(e.kind == "safety_stop" for e in t.events):
            # a plan slower than the wall-clock deadline (a stalled machine) stops at once
            assert c == STOP and "plan_overrun" in [e.kind for e in t.events], t.events
        else:
            assert abs(c.v - prev.v) <= 0.3 / 15 + 1e-9  # otherwise the speed ramps
        prev = c
    assert max(t.robot_cmd.v for t in ticks) > 0.1
    robot = s.lab.robot
    assert robot.stopped and robot.pushed[-1][1:] == (0.0, 0.0)
    assert abs(robot.lift.status["pos"] - s.runner.scene.lift_height) < 0.01
    assert not robot.end_of_arm.get_joint("wrist_yaw").torque_enabled
    meta = json.loads((Path(result.recording) / "meta.json").read_text())
    assert meta["outcome"]["kind"] == "goal" and meta["safety"]["overrun"] == "enforce"


def _first(ticks, pred):
    return next(i for i, t in enumerate(ticks) if pred(t))


def _kinds(tick):
    return [(e.kind, e.cause.split(":")[0]) for e in tick.events]


@pytest.mark.parametrize(
    ("fault", "visible", "reason"),
    [
        ("stale_mocap@3", lambda t: t.obs.mocap_age > 0.2, "stale_mocap"),
        ("frozen_odom@3", lambda t: t.obs.odom_age > 0.2, "stale_odom"),
        ("exception@3", lambda t: any(e.kind == "agent_error" for e in t.events), "agent_error"),
        ("nan@3", lambda t: any(e.kind == "agent_nan" for e in t.events), "agent_nan"),
        ("slow_plan@3", lambda t: any(e.kind == "plan_overrun" for e in t.events), "plan_overrun"),
        (
            "runstop@3+1",
            lambda t: t.i > 0 and t.obs.t >= 3.0 and t.truth.get("runstop") == 1,
            "runstop",
        ),
    ],
)
def test_each_fault_gives_a_zero_command_within_one_tick_and_an_event(fault, visible, reason):
    s = session(max_time=6.0, inject=(fault,))
    _, ticks = run_ticks(s)
    i = _first(ticks, visible)
    assert ticks[i - 1].robot_cmd.v > 0.01  # the robot was moving before
    assert 2.9 < ticks[i].t < 3.5
    assert ticks[i].robot_cmd == STOP
    assert ("safety_stop", reason) in _kinds(ticks[i])
    later = _first(ticks, lambda t: t.i > i and ("safety_resume", "cleared") in _kinds(t))
    assert all(t.robot_cmd == STOP for t in ticks[i:later])
    assert ticks[-1].outcome is not None and s.lab.robot.stopped


def test_the_wrist_torque_is_disabled_again_after_a_runstop_release():
    s = session(max_time=6.0, inject=("runstop@2+1",))
    _, ticks = run_ticks(s)
    wrist = s.lab.robot.end_of_arm.get_joint("wrist_yaw")
    t0 = s.lab.t0
    enabled = [t for t, on in wrist.torque_log if on]
    assert enabled and 2.9 < enabled[0] - t0 < 3.1  # stretch_body's sentry turned it back on
    redisabled = [t for t, on in wrist.torque_log if not on and t > enabled[-1]]
    assert redisabled and redisabled[0] - enabled[-1] <= 2 / 15
    assert not wrist.torque_enabled
    assert any(e.kind == "runstop_released" for t in ticks for e in t.events)
    assert s.lab.robot.base.wheels == (0.0, 0.0)


def test_a_yaw_flip_is_recorded_and_does_not_turn_the_person():
    s = session(max_time=4.0, inject=("yaw_flip@2+0.5",))
    _, ticks = run_ticks(s)
    assert any(e.kind == "yaw_flip" for t in ticks for e in t.events)
    yaws = [t.obs.tf_map_human[2] for t in ticks]
    jumps = [abs(math.remainder(b - a, 2 * math.pi)) for a, b in zip(yaws, yaws[1:], strict=False)]
    assert max(jumps) < 1.0
    assert all(t.robot_cmd != STOP for t in ticks[20:-1])


@pytest.mark.parametrize("exc", [RuntimeError("console crashed"), KeyboardInterrupt()])
def test_the_robot_is_stopped_when_the_loop_dies(exc, tmp_path):
    s = session(max_time=10.0, out=str(tmp_path))

    def on_tick(tick):
        if tick.i == 40:
            raise exc

    with pytest.raises(type(exc)):
        s.runner.run(on_tick=on_tick)
    robot = s.lab.robot
    assert robot.stopped and robot.pushed[-1][1:] == (0.0, 0.0)
    assert max(abs(w) for w in robot.pushed[-2][1:]) > 0.0  # it was moving until then
    meta = json.loads((s.recorder.path / "meta.json").read_text())
    assert meta["outcome"]["kind"] == ("aborted" if isinstance(exc, KeyboardInterrupt) else "error")


def test_dry_run_records_commands_but_never_moves_the_robot():
    s = session(max_time=3.0, dry_run=True)
    _, ticks = run_ticks(s)
    robot = s.lab.robot
    assert max(t.robot_cmd.v for t in ticks) > 0.01
    assert robot.pushed == [(robot.pushed[0][0], 0.0, 0.0)]  # only the stop on close
    assert robot.lift.status["pos"] == pytest.approx(0.3) and robot.arm.status["pos"] == 0.0


def test_console_keys_stop_resume_and_end_and_the_screen_shows_the_state():
    s = session(max_time=20.0)
    out = io.StringIO()
    console = Console(s.runner, s.safety, "test", stream=out)
    seen = []

    def on_tick(tick):
        console.on_tick(tick)
        seen.append(tick)
        if tick.i == 30:
            console.press(" ")
        if tick.i == 45:
            console.press("r")
        if tick.i == 60:
            console.press("q")

    result = s.runner.run(on_tick=on_tick)
    assert result.outcome.kind == "aborted" and "(q)" in result.outcome.cause
    assert all(t.robot_cmd == STOP for t in seen[31:46])
    assert seen[50].robot_cmd != STOP
    assert "safety_stop: operator_stop: operator stop key" in out.getvalue()
    screen = "\n".join(console.screen(seen[20]))
    assert "entropy_bits" in screen or ROBOT != "icmpc"
    assert "data age" in screen and "keys:" in screen


def test_robot_command_runs_the_fake_lab_and_reports_bad_input(tmp_path, capsys):
    from sandbox.cli import main

    code = main(
        [
            "robot",
            "--driver",
            "fake",
            "--robot",
            ROBOT,
            "--max-time",
            "2",
            "--inject",
            "nan@1",
            "--out",
            str(tmp_path),
        ]
    )
    out = capsys.readouterr().out
    assert code == 0 and "recording: " in out and "agent_nan" in out
    assert main(["robot", "--driver", "fake", "--inject", "fire@1"]) == 2
    assert "expected KIND@SECONDS[+DURATION]" in capsys.readouterr().err
    assert main(["robot", "--inject", "runstop@1", "--mocap", "natnet://127.0.0.1"]) == 2
    assert "needs --driver fake" in capsys.readouterr().err
    assert main(["robot", "--driver", "fake", "--set", "safety.enabled=false"]) == 2
