"""`main.py robot` against stretch_body that cannot be imported or started: each way is one line
on stderr naming what to do, exit code 2, nothing on stdout and no recording.

stretch_body is replaced by a package served from `sys.meta_path` whose `stretch_body.robot`
runs a given body (raise an import error, print and exit as stretch_body does, or define a
`Robot` whose startup refuses); the last tests drive the installed stretch_body, when there is
one, as far as it goes on a machine without the robot's hardware.
"""

from __future__ import annotations

import ast
import importlib.abc
import importlib.util
import io
import json
import logging
import os
import subprocess
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from types import ModuleType

import pytest

from agents.stretch.body_import import FLEET_FILES, captured_output
from agents.stretch.fake_robot import FakeRobot
from sandbox.cli import main

ROOT = Path(__file__).resolve().parents[1]
NOT_A_STRETCH = "this is not a configured Stretch; rehearse with --driver fake"
ROBOT = ["robot", "--scene", "lab", "--mocap", "natnet://127.0.0.1"]


class _StretchBody(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """`stretch_body` as a package whose `stretch_body.robot` runs `body(module)`."""

    def __init__(self, body: Callable[[ModuleType], None]) -> None:
        self.body, self.imported = body, False

    def find_spec(self, name, path=None, target=None):
        if name in ("stretch_body", "stretch_body.robot"):
            return importlib.util.spec_from_loader(name, self, is_package=name == "stretch_body")
        return None

    def create_module(self, spec):
        return None

    def exec_module(self, module: ModuleType) -> None:
        if module.__name__ == "stretch_body.robot":
            self.imported = True
            self.body(module)


@pytest.fixture
def stretch_body(monkeypatch) -> Iterator[Callable[[Callable[[ModuleType], None]], _StretchBody]]:
    """Install a stand-in stretch_body; the real one (if any) is back afterwards."""
    saved = {k: v for k, v in sys.modules.items() if k.split(".")[0] == "stretch_body"}

    def install(body: Callable[[ModuleType], None]) -> _StretchBody:
        for k in saved:
            monkeypatch.delitem(sys.modules, k)
        finder = _StretchBody(body)
        monkeypatch.setattr(sys, "meta_path", [finder, *sys.meta_path])
        return finder

    yield install
    for k in [k for k in sys.modules if k.split(".")[0] == "stretch_body"]:
        del sys.modules[k]
    sys.modules.update(saved)


@pytest.fixture
def fleet(tmp_path, monkeypatch) -> Path:
    """A fleet directory with both parameter files, named by HELLO_FLEET_PATH/HELLO_FLEET_ID."""
    path = tmp_path / "fleet" / "stretch-re2-0000"
    path.mkdir(parents=True)
    for name in FLEET_FILES:
        (path / name).write_text("robot: {}\n")
    monkeypatch.setenv("HELLO_FLEET_PATH", str(path.parent))
    monkeypatch.setenv("HELLO_FLEET_ID", path.name)
    return path


def run_robot(capsys, tmp_path, *extra: str) -> tuple[str, str]:
    """Run the robot command; assert exit 2, nothing on stdout, no recording; (stderr, out)."""
    out = tmp_path / "recordings"
    code = main([*ROBOT, "--out", str(out), *extra])
    captured = capsys.readouterr()
    assert (code, captured.out) == (2, "")
    assert not out.exists()  # nothing recorded for a trial that never started
    return captured.err, str(out)


def raising(exc: BaseException, said: str = "") -> Callable[[ModuleType], None]:
    def body(module: ModuleType) -> None:
        if said:
            print(said)  # stretch_body prints its reason to stdout, then exits
        raise exc

    return body


# -- not installed, a library missing -------------------------------------------------------
def test_stretch_body_not_installed(monkeypatch, capsys, tmp_path):
    monkeypatch.setitem(sys.modules, "stretch_body", None)  # what find_spec reports as absent
    err, _ = run_robot(capsys, tmp_path, "--dry-run")
    assert err == (
        "error: stretch_body is not installed (the [robot] extra): pip install -e '.[robot]' "
        "(see the README, Run it on the Stretch); without a Stretch, rehearse with --driver fake\n"
    )


@pytest.mark.parametrize(
    ("exc", "line"),
    [
        (
            ImportError(
                "libusb-1.0.so.0: cannot open shared object file: No such file or directory",
                name="pyrealsense2.pyrealsense2",
            ),
            "stretch_body is installed but the system library libusb-1.0.so.0 is missing "
            "(pyrealsense2 needs it): sudo apt-get install libusb-1.0-0",
        ),
        (
            ImportError(
                "libportaudio.so.2: cannot open shared object file: No such file or directory",
                name="pyaudio._portaudio",
            ),
            "stretch_body is installed but the system library libportaudio.so.2 is missing "
            "(pyaudio needs it): sudo apt-get install libportaudio2",
        ),
        (
            ModuleNotFoundError("No module named 'yaml'", name="yaml"),
            "stretch_body is installed but its dependency yaml is not (No module named 'yaml'): "
            "pip install -e '.[robot]' (see the README, Run it on the Stretch)",
        ),
    ],
)
def test_a_missing_library_is_named_with_what_to_install(
    exc, line, stretch_body, fleet, capsys, tmp_path
):
    stretch_body(raising(exc))
    err, _ = run_robot(capsys, tmp_path, "--dry-run")
    assert err == f"error: {line} (--verbose shows stretch_body's output)\n"


# -- not a configured Stretch ---------------------------------------------------------------
def _unset(monkeypatch, fleet, name):
    monkeypatch.delenv(name)


def _no_dir(monkeypatch, fleet, name):
    monkeypatch.setenv("HELLO_FLEET_ID", "stretch-re2-1234")


def _empty(monkeypatch, fleet, name):
    for f in FLEET_FILES:
        (fleet / f).unlink()


def _no_config(monkeypatch, fleet, name):
    (fleet / "stretch_configuration_params.yaml").unlink()


@pytest.mark.parametrize(
    ("setup", "name", "says"),
    [
        (
            _unset,
            "HELLO_FLEET_PATH",
            "stretch_body: HELLO_FLEET_PATH is not set (a Stretch "
            "keeps its calibration in $HELLO_FLEET_PATH/$HELLO_FLEET_ID/)",
        ),
        (
            _unset,
            "HELLO_FLEET_ID",
            "stretch_body: HELLO_FLEET_ID is not set (a Stretch "
            "keeps its calibration in $HELLO_FLEET_PATH/$HELLO_FLEET_ID/)",
        ),
        (
            _no_dir,
            "",
            "stretch_body: the fleet directory {parent}/stretch-re2-1234 "
            "($HELLO_FLEET_PATH/$HELLO_FLEET_ID) does not exist",
        ),
        (
            _empty,
            "",
            "stretch_body: the fleet directory {fleet} has no "
            "stretch_user_params.yaml and no stretch_configuration_params.yaml",
        ),
        (
            _no_config,
            "",
            "stretch_body: the fleet directory {fleet} has no stretch_configuration_params.yaml",
        ),
    ],
)
def test_no_stretch_configuration_is_found_before_stretch_body_is_imported(
    setup, name, says, stretch_body, fleet, monkeypatch, capsys, tmp_path
):
    finder = stretch_body(raising(AssertionError("imported")))
    setup(monkeypatch, fleet, name)
    err, _ = run_robot(capsys, tmp_path, "--dry-run")
    says = says.format(parent=fleet.parent, fleet=fleet)
    assert err == f"error: {says}: {NOT_A_STRETCH}\n"
    assert not finder.imported


def test_stretch_body_exiting_while_it_reads_the_configuration(
    stretch_body, fleet, capsys, tmp_path
):
    said = f"Unable to find file: {fleet}/stretch_user_params.yaml"
    stretch_body(raising(SystemExit(1), said))
    err, _ = run_robot(capsys, tmp_path, "--dry-run")
    assert err == (
        f"error: stretch_body stopped while reading this robot's configuration ({said}); check "
        f"stretch_user_params.yaml and stretch_configuration_params.yaml in {fleet} "
        "(--verbose shows stretch_body's output)\n"
    )
    err, _ = run_robot(capsys, tmp_path, "--dry-run", "--verbose")
    first, *rest = err.splitlines()
    assert first.startswith("error: stretch_body stopped") and "--verbose" not in first
    assert rest[0] == said and "SystemExit: 1" in rest  # what it printed, then the traceback


def test_another_error_while_importing_names_the_configuration(
    stretch_body, fleet, capsys, tmp_path
):
    stretch_body(raising(KeyError("model_name")))
    err, _ = run_robot(capsys, tmp_path, "--dry-run")
    assert err == (
        "error: stretch_body failed to import (KeyError: 'model_name'); check "
        f"stretch_user_params.yaml and stretch_configuration_params.yaml in {fleet} "
        "(--verbose shows stretch_body's output)\n"
    )


# -- startup refused --------------------------------------------------------------------------
def robot_class(startup: Callable[[FakeRobot], bool], runstop: bool = False):
    class Robot(FakeRobot):
        def __init__(self) -> None:
            super().__init__()
            self.pimu.status["runstop_event"] = runstop

        def startup(self, *args, **kw) -> bool:
            ok = super().startup()
            return startup(self) and ok

    def body(module: ModuleType) -> None:
        module.Robot = Robot

    return body


def _locked(robot: FakeRobot) -> bool:
    print('Another process is already using Stretch. Try running "stretch_free_robot_process.py"')
    return False


def _no_hardware(robot: FakeRobot) -> bool:
    for port in ("/dev/hello-pimu", "/dev/hello-motor-lift"):
        line = f"[ERROR] [x]: SerialException(2): could not open port {port}: [Errno 2]"
        print(line, file=sys.stderr)  # stretch_body logs these to the console
    print("HW Not Valid")
    return False


HINT = " (--verbose shows stretch_body's output)"


@pytest.mark.parametrize(
    ("startup", "says"),
    [
        (
            _locked,
            ": another process is using the robot (pid 4321, in {pid_file}); end it, or "
            f"run stretch_free_robot_process.py{HINT}",
        ),
        (
            _no_hardware,
            ": no robot hardware answered (could not open /dev/hello-pimu and 1 "
            "more of its ports); run on the Stretch's own computer with the robot switched on, "
            f"or rehearse with --driver fake{HINT}",
        ),
        (
            lambda robot: False,
            "; check that the robot is switched on and that no other process "
            "holds it (stretch_free_robot_process.py)",
        ),
    ],
)
def test_a_refused_startup_says_why(
    startup, says, stretch_body, fleet, monkeypatch, capsys, tmp_path
):
    from agents.stretch import startup as startup_module

    pid_file = tmp_path / "stretch_body_robot_pid.txt"  # the lock holder's pid
    pid_file.write_text("4321")
    monkeypatch.setattr(startup_module, "BODY_PID_FILE", pid_file)
    stretch_body(robot_class(startup))
    err, _ = run_robot(capsys, tmp_path, "--dry-run")
    says = says.format(pid_file=pid_file)
    assert err == f"error: stretch_body: Robot.startup() returned False{says}\n"


def test_an_engaged_runstop_refuses_a_real_run_but_not_a_dry_run(
    stretch_body, fleet, capsys, tmp_path
):
    stretch_body(robot_class(lambda robot: True, runstop=True))
    err, _ = run_robot(capsys, tmp_path)
    assert err == (
        "error: the robot's runstop is engaged (pimu runstop_event); release it (press the "
        "runstop button once) and start again, or rehearse the trial with --dry-run\n"
    )
    # a dry run moves nothing: it gets as far as motion capture (nothing listens here)
    err, _ = run_robot(capsys, tmp_path, "--dry-run", "--set", "mocap.ready_timeout=0.2")
    assert err.startswith("error: natnet://127.0.0.1: no NatNet server answered within 0.2 s")


def test_captured_output_reroutes_a_console_handler_made_meanwhile():
    logger = logging.getLogger("test_capture_made_meanwhile")
    logger.propagate = False
    try:
        with captured_output() as buf:
            handler = logging.StreamHandler()  # on sys.stderr, which is the buffer now
            logger.addHandler(handler)
            logger.error("while captured")
        assert buf.getvalue() == "while captured\n"
        assert handler.stream is sys.stderr
    finally:
        logger.handlers.clear()


# -- the installed stretch_body, without the robot's hardware --------------------------------
def _installed_stretch_body() -> Path:
    spec = importlib.util.find_spec("stretch_body")
    if spec is None or not spec.submodule_search_locations:
        pytest.skip("stretch_body is not installed (the [robot] extra)")
    if Path("/dev/hello-pimu").exists():
        pytest.skip("this machine has a Stretch's hardware; the test needs a machine without")
    return Path(next(iter(spec.submodule_search_locations)))


def _template_fleet(pkg: Path, root: Path) -> dict[str, str]:
    """A fleet directory made from stretch_body's RE2 templates; the environment naming it."""
    tree = ast.parse((pkg / "robot_params_RE2V0.py").read_text(encoding="utf-8"))
    values = {
        n.targets[0].id: ast.literal_eval(n.value)
        for n in tree.body
        if isinstance(n, ast.Assign)
        and isinstance(n.targets[0], ast.Name)
        and n.targets[0].id in ("user_params_template", "configuration_params_template")
    }
    path = root / "fleet" / "stretch-re2-0000"
    path.mkdir(parents=True)
    (path / FLEET_FILES[0]).write_text(json.dumps(values["user_params_template"]))  # YAML
    (path / FLEET_FILES[1]).write_text(json.dumps(values["configuration_params_template"]))
    env = {**os.environ, "HELLO_FLEET_PATH": str(path.parent), "HELLO_FLEET_ID": path.name}
    probe = subprocess.run(
        [sys.executable, "-c", "import stretch_body.robot"],
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    if probe.returncode != 0:
        last = (probe.stdout + probe.stderr).strip().splitlines()[-1:]
        pytest.skip(f"stretch_body is installed but not importable here: {' '.join(last)}")
    return env


def _robot_command(env: dict[str, str], tmp_path: Path) -> subprocess.CompletedProcess:
    out = tmp_path / "recordings"
    cmd = [sys.executable, "main.py", *ROBOT, "--dry-run", "--out", str(out)]
    done = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert not out.exists()
    return done


def test_the_installed_stretch_body_without_hardware_is_one_line(tmp_path):
    env = _template_fleet(_installed_stretch_body(), tmp_path)
    done = _robot_command(env, tmp_path)
    assert (done.returncode, done.stdout) == (2, "")
    assert done.stderr.startswith(
        "error: stretch_body: Robot.startup() returned False: no robot hardware answered "
        "(could not open /dev/hello-"
    )
    assert done.stderr.count("\n") == 1


def test_the_installed_stretch_body_held_by_another_process_is_one_line(tmp_path):
    env = _template_fleet(_installed_stretch_body(), tmp_path)
    holder = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "from stretch_body import hello_utils as h; import sys; "
            "ok, lock = h.acquire_body_filelock(); print(ok, flush=True); sys.stdin.read()",
        ],
        env=env,
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout is not None and holder.stdout.readline().strip() == "True"
        done = _robot_command(env, tmp_path)
    finally:
        holder.communicate("", timeout=60)
    assert (done.returncode, done.stdout) == (2, "")
    assert done.stderr == (
        "error: stretch_body: Robot.startup() returned False: another process is using the robot "
        f"(pid {holder.pid}, in /tmp/stretch_pid_dir/stretch_body_robot_pid.txt); end it, or run "
        "stretch_free_robot_process.py (--verbose shows stretch_body's output)\n"
    )


def test_captured_output_leaves_the_streams_as_they_were():
    before = (sys.stdout, sys.stderr)
    with captured_output() as buf:
        print("inside")
    assert (sys.stdout, sys.stderr) == before and buf.getvalue() == "inside\n"
    assert isinstance(buf, io.StringIO)
