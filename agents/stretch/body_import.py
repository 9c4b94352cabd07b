"""stretch_body, imported: the configuration checks that come first, the import and its failures
as one line each, and stretch_body's own output kept off the terminal.

stretch_body reads the robot's calibration while it is being imported, from the fleet directory
`$HELLO_FLEET_PATH/$HELLO_FLEET_ID/` (`stretch_user_params.yaml`,
`stretch_configuration_params.yaml`). When something is wrong it prints to stdout and calls
`sys.exit(1)`, or raises a KeyError for an unset variable; a missing system library surfaces as
an ImportError of one of its dependencies (pyrealsense2 needs libusb). So the cheap checks run
first, without importing it:

    installed? (find_spec)  →  HELLO_FLEET_PATH, HELLO_FLEET_ID, the fleet directory and its
    two files  →  import stretch_body.robot with its output captured  →  Robot()

Every failure is a `StretchError` whose message is one line saying what to do; what stretch_body
printed (and the traceback of an import error) is kept in `StretchError.detail`, which
`main.py robot --verbose` prints. When nothing fails, the captured output is passed on to
stderr, so a success hides nothing. `load_stretch_robot` is the one place that builds a
`stretch_body.robot.Robot`.
"""

from __future__ import annotations

import contextlib
import importlib
import importlib.util
import io
import logging
import os
import re
import sys
import traceback
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

__all__ = [
    "FLEET_FILES",
    "StretchError",
    "captured_output",
    "fleet_directory",
    "import_robot_class",
    "load_stretch_robot",
]

FLEET_FILES = ("stretch_user_params.yaml", "stretch_configuration_params.yaml")
NOT_A_STRETCH = "this is not a configured Stretch; rehearse with --driver fake"
FLEET_VARIABLES = ("HELLO_FLEET_PATH", "HELLO_FLEET_ID")
INSTALL = "pip install -e '.[robot]' (see the README, Run it on the Stretch)"
NOT_INSTALLED = (
    f"stretch_body is not installed (the [robot] extra): {INSTALL}; "
    "without a Stretch, rehearse with --driver fake"
)
# shared libraries that importing stretch_body 0.7.31 loads, and the Debian/Ubuntu package of each
SYSTEM_LIBRARIES = {
    "libusb-1.0.so.0": "libusb-1.0-0",  # pyrealsense2
    "libudev.so.1": "libudev1",  # pyrealsense2
    "libportaudio.so.2": "libportaudio2",  # pyaudio (built with portaudio19-dev)
    "libGL.so.1": "libgl1",  # opencv-contrib-python
    "libgthread-2.0.so.0": "libglib2.0-0",  # opencv-contrib-python
    "libglib-2.0.so.0": "libglib2.0-0",  # opencv-contrib-python
    "libxcb.so.1": "libxcb1",  # opencv-contrib-python
}
_MISSING_LIBRARY = re.compile(r"(?P<lib>[\w.+-]+\.so[\w.]*): cannot open shared object file")
_PROJECT_LOGGERS = ("agents", "sandbox", "scenes")


class StretchError(RuntimeError):
    """The robot cannot be used (not installed, not configured, startup refused, a device not
    valid, not homed). The message is one line; `detail` holds what stretch_body printed."""

    def __init__(self, message: str, detail: str = "") -> None:
        super().__init__(message)
        self.detail = detail


def fleet_directory(environ: Mapping[str, str] | None = None) -> Path:
    """The robot's fleet directory, `$HELLO_FLEET_PATH/$HELLO_FLEET_ID`, with both parameter
    files in it; StretchError (this is not a configured Stretch) otherwise."""
    env = os.environ if environ is None else environ
    unset = [k for k in FLEET_VARIABLES if not env.get(k)]
    if unset:
        verb = "is" if len(unset) == 1 else "are"
        raise StretchError(
            f"stretch_body: {' and '.join(unset)} {verb} not set (a Stretch keeps its "
            f"calibration in $HELLO_FLEET_PATH/$HELLO_FLEET_ID/): {NOT_A_STRETCH}"
        )
    path = Path(env["HELLO_FLEET_PATH"]) / env["HELLO_FLEET_ID"]
    if not path.is_dir():
        raise StretchError(
            f"stretch_body: the fleet directory {path} ($HELLO_FLEET_PATH/$HELLO_FLEET_ID) "
            f"does not exist: {NOT_A_STRETCH}"
        )
    missing = [name for name in FLEET_FILES if not (path / name).is_file()]
    if missing:
        raise StretchError(
            f"stretch_body: the fleet directory {path} has no {' and no '.join(missing)}: "
            f"{NOT_A_STRETCH}"
        )
    return path


def _console_handlers() -> list[logging.StreamHandler]:
    loggers = [logging.getLogger()] + [
        lg for lg in logging.Logger.manager.loggerDict.values() if isinstance(lg, logging.Logger)
    ]
    return [
        h
        for lg in loggers
        for h in lg.handlers
        if isinstance(h, logging.StreamHandler) and not isinstance(h, logging.FileHandler)
    ]


@contextlib.contextmanager
def captured_output() -> Iterator[io.StringIO]:
    """While inside, stdout, stderr and the loggers' console handlers write to the buffer this
    yields. A console handler made meanwhile (stretch_body configures logging when imported)
    writes to the real stderr afterwards."""
    buf, stderr = io.StringIO(), sys.stderr
    saved = [(h, h.stream) for h in _console_handlers()]
    for h, _ in saved:
        h.setStream(buf)
    try:
        with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(buf):
            yield buf
    finally:
        for h, stream in saved:
            h.setStream(stream)
        for h in _console_handlers():
            if h.stream is buf:
                h.setStream(stderr)


def _enable_project_loggers() -> None:
    """stretch_body's logging configuration disables the loggers made before it
    (`disable_existing_loggers`); this project's own are turned back on."""
    for name, lg in logging.Logger.manager.loggerDict.items():
        if isinstance(lg, logging.Logger) and name.split(".")[0] in _PROJECT_LOGGERS:
            lg.disabled = False


def _first_line(text: str) -> str:
    return next((line.strip() for line in text.splitlines() if line.strip()), "")


def _import_failure(exc: ImportError, fleet: Path, detail: str) -> StretchError | None:
    """The StretchError of an ImportError: a system library, stretch_body itself, a robot
    model or a dependency missing; None for another kind."""
    name = exc.name or ""
    found = _MISSING_LIBRARY.search(str(exc))
    if found:
        lib, needs = found["lib"], name.split(".")[0] or "stretch_body"
        package = SYSTEM_LIBRARIES.get(lib)
        todo = f"sudo apt-get install {package}" if package else f"install the package of {lib}"
        return StretchError(
            f"stretch_body is installed but the system library {lib} is missing ({needs} "
            f"needs it): {todo}",
            detail,
        )
    if name in ("stretch_body", "stretch_body.robot"):
        return StretchError(NOT_INSTALLED)
    if name.startswith("stretch_body.robot_params_"):
        model = name.removeprefix("stretch_body.robot_params_")
        return StretchError(
            f"stretch_body: this stretch_body has no robot model {model!r} (robot.model_name); "
            f"check {' and '.join(FLEET_FILES)} in {fleet}",
            detail,
        )
    if isinstance(exc, ModuleNotFoundError) and name:
        return StretchError(
            f"stretch_body is installed but its dependency {name.split('.')[0]} is not "
            f"({exc}): {INSTALL}",
            detail,
        )
    return None


def import_error(exc: BaseException, fleet: Path, output: str) -> StretchError:
    """The one-line StretchError for `exc`, raised while importing stretch_body.robot with the
    fleet directory `fleet`; `output` is what stretch_body printed meanwhile."""
    detail = output + "".join(traceback.format_exception(exc))
    config = f"check {' and '.join(FLEET_FILES)} in {fleet}"
    failure = _import_failure(exc, fleet, detail) if isinstance(exc, ImportError) else None
    if failure is not None:
        return failure
    if isinstance(exc, KeyError) and exc.args and exc.args[0] in FLEET_VARIABLES:
        return StretchError(f"stretch_body: {exc.args[0]} is not set: {NOT_A_STRETCH}", detail)
    if isinstance(exc, SystemExit):
        said = _first_line(output) or f"exit code {exc.code}"
        return StretchError(
            f"stretch_body stopped while reading this robot's configuration ({said}); {config}",
            detail,
        )
    return StretchError(
        f"stretch_body failed to import ({type(exc).__name__}: {exc}); {config}", detail
    )


def import_robot_class() -> Any:
    """`stretch_body.robot.Robot`, after the cheap checks; StretchError, one line, if it cannot
    be imported (not installed, not configured, a system library or dependency missing)."""
    try:
        spec = importlib.util.find_spec("stretch_body")
    except (ImportError, ValueError):
        spec = None
    if spec is None:
        raise StretchError(NOT_INSTALLED)
    fleet = fleet_directory()
    with captured_output() as out:
        try:
            module = importlib.import_module("stretch_body.robot")
        except (Exception, SystemExit) as exc:
            failed: BaseException | None = exc
        else:
            failed = None
    if failed is not None:
        raise import_error(failed, fleet, out.getvalue()) from None
    _enable_project_loggers()
    sys.stderr.write(out.getvalue())
    return module.Robot


def load_stretch_robot() -> Any:
    """A `stretch_body.robot.Robot`, built (not started); StretchError if it cannot be."""
    robot_class = import_robot_class()
    with captured_output() as out:
        try:
            robot = robot_class()
        except (Exception, SystemExit) as exc:
            failed: BaseException | None = exc
        else:
            failed = None
    text = out.getvalue()
    if failed is not None:
        said = _first_line(text) or f"{type(failed).__name__}: {failed}"
        raise StretchError(
            f"stretch_body could not build the robot from its configuration ({said}); check "
            f"{' and '.join(FLEET_FILES)} in {fleet_directory()}",
            text + "".join(traceback.format_exception(failed)),
        ) from None
    sys.stderr.write(text)
    return robot
