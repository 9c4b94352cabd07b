"""Keyboard and gamepads → the person's walking velocity, the teleoperated robot's command and
the app's actions, through one event handler (`InputHub.handle`).

Held keys are tracked from KEYDOWN/KEYUP events (not `pygame.key.get_pressed`) and stick axes
from JOYAXISMOTION events, so synthetic events drive it exactly like real ones. Pads are kept in
the order they were plugged in: the first walks the person (it takes over from the keyboard while
its stick is deflected), the second drives the robot when the robot is teleoperated. Unplugging
a pad drops its role; the keyboard always works. Screen up is map +y, so W walks toward +y.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any

import pygame

from agents.types import HumanCommand, Observation, RobotCommand

# --- actions the app understands -------------------------------------------------------------
PAUSE, STEP, RESET, NEXT_START, NEXT_ROBOT, PREV_ROBOT = (
    "pause",
    "step",
    "reset",
    "next_start",
    "next_robot",
    "prev_robot",
)
SLOWMO, HELP, QUIT, SCREENSHOT, ADVANCE, BACK = (
    "slowmo",
    "help",
    "quit",
    "screenshot",
    "advance",
    "back",
)
BELIEF, PLANNER, MODEL, TUNING, ALL_OVERLAYS = "belief", "planner", "model", "tuning", "overlays"
TUNE_NEXT, TUNE_UP, TUNE_DOWN, TUNE_RESET = "tune_next", "tune_up", "tune_down", "tune_reset"
SEEK_BACK, SEEK_FWD, STEP_BACK, SPEED_UP, SPEED_DOWN, HOME, END = (
    "seek_back",
    "seek_fwd",
    "step_back",
    "speed_up",
    "speed_down",
    "home",
    "end",
)


@dataclass(frozen=True)
class Binding:
    """Keys (pygame key codes) that trigger `action`; `shift` True/False/None (don't care)."""

    keys: tuple[int, ...]
    action: str
    label: str  # the keys as shown in the help
    help: str
    shift: bool | None = None


K = pygame
PLAY_BINDINGS: tuple[Binding, ...] = (
    Binding((K.K_SPACE, K.K_p), PAUSE, "Space / P", "pause / resume"),
    Binding((K.K_PERIOD,), STEP, ".", "single step (while paused)"),
    Binding((K.K_r,), RESET, "R", "reset: the same trial again (new recording)"),
    Binding((K.K_n,), NEXT_START, "N", "next start configuration"),
    Binding((K.K_c,), NEXT_ROBOT, "C", "next robot controller (a new trial)", shift=False),
    Binding((K.K_c,), PREV_ROBOT, "Shift+C", "previous robot controller", shift=True),
    Binding((K.K_z,), SLOWMO, "Z", "slow motion: 1x, 1/2x, 1/4x"),
    Binding((K.K_1,), BELIEF, "1", "belief overlay: P(side), entropy, winding numbers"),
    Binding((K.K_2,), PLANNER, "2", "planner overlay: rollouts, plan, person's predicted path"),
    Binding((K.K_3,), MODEL, "3", "model overlay: prior map and likelihood arrows, LEFT/RIGHT/off"),
    Binding((K.K_4,), TUNING, "4", "live tuning panel"),
    Binding((K.K_0,), ALL_OVERLAYS, "0", "all overlays on / off"),
    Binding((K.K_t,), TUNE_NEXT, "T", "tuning: next parameter (w_ent, w_obs, clearance, samples)"),
    Binding((K.K_EQUALS, K.K_PLUS, K.K_KP_PLUS), TUNE_UP, "+", "tuning: increase"),
    Binding((K.K_MINUS, K.K_KP_MINUS), TUNE_DOWN, "-", "tuning: decrease"),
    Binding((K.K_BACKSPACE,), TUNE_RESET, "Backspace", "tuning: back to the defaults"),
    Binding((K.K_RETURN, K.K_KP_ENTER, K.K_PAGEDOWN), ADVANCE, "Enter", "tour: next page"),
    Binding((K.K_PAGEUP,), BACK, "Page Up", "tour: previous page"),
    Binding((K.K_h, K.K_F1, K.K_SLASH), HELP, "H / F1", "this help"),
    Binding((K.K_F12,), SCREENSHOT, "F12", "save a screenshot next to the recordings"),
    Binding((K.K_ESCAPE,), QUIT, "Esc", "close the help, or quit"),
)
REPLAY_BINDINGS: tuple[Binding, ...] = (
    Binding((K.K_SPACE, K.K_p), PAUSE, "Space / P", "pause / play"),
    Binding((K.K_PERIOD,), STEP, ".", "one tick forward"),
    Binding((K.K_COMMA,), STEP_BACK, ",", "one tick back"),
    Binding((K.K_RIGHT, K.K_d), SEEK_FWD, "Right", "forward 1 s (Shift: 10 s)"),
    Binding((K.K_LEFT, K.K_a), SEEK_BACK, "Left", "back 1 s (Shift: 10 s)"),
    Binding((K.K_HOME,), HOME, "Home", "to the start"),
    Binding((K.K_END,), END, "End", "to the end"),
    Binding((K.K_RIGHTBRACKET, K.K_EQUALS, K.K_PLUS), SPEED_UP, "] / +", "faster (up to 8x)"),
    Binding((K.K_LEFTBRACKET, K.K_MINUS), SPEED_DOWN, "[ / -", "slower (down to 1/8x)"),
    Binding((K.K_1,), BELIEF, "1", "belief overlay"),
    Binding((K.K_2,), PLANNER, "2", "planner overlay (rollouts only with --debug runs)"),
    Binding((K.K_3,), MODEL, "3", "model overlay: LEFT/RIGHT/off"),
    Binding((K.K_0,), ALL_OVERLAYS, "0", "all overlays on / off"),
    Binding((K.K_h, K.K_F1, K.K_SLASH), HELP, "H / F1", "this help"),
    Binding((K.K_F12,), SCREENSHOT, "F12", "save a screenshot"),
    Binding((K.K_ESCAPE,), QUIT, "Esc", "close the help, or quit"),
)
MOVE_HELP = (
    ("W A S D / arrows", "walk the person (diagonals too)"),
    ("Shift (held)", "walk slowly"),
    ("I J K L", "drive the robot (with --robot teleop)"),
    ("Gamepad 1", "left stick walks the person"),
    ("Pad buttons", "Start pause, Back reset, Y next start, X next controller, A next page"),
    ("Gamepad 2", "left stick drives the robot (teleop)"),
    ("Mouse wheel / drag", "zoom / pan; Home: fit the view"),
)
# Xbox-style button numbers as SDL reports them.
PAD_BUTTONS: dict[int, str] = {7: PAUSE, 6: RESET, 3: NEXT_START, 2: NEXT_ROBOT, 0: ADVANCE}

_UP, _DOWN = (K.K_w, K.K_UP), (K.K_s, K.K_DOWN)
_LEFT, _RIGHT = (K.K_a, K.K_LEFT), (K.K_d, K.K_RIGHT)
_SHIFT = (K.K_LSHIFT, K.K_RSHIFT)


@dataclass(frozen=True)
class InputConfig:
    """Speeds and dead zones of the person's and the teleoperated robot's inputs.

    Attributes:
        walk_speed: keyboard walking speed, m/s.
        slow_speed: walking speed with Shift held, m/s.
        pad_speed: walking speed at full stick deflection, m/s.
        deadzone: stick deflection (0..1) below which a stick reads as centred.
        robot_v: teleop forward speed at full input, m/s.
        robot_omega: teleop turn rate at full input, rad/s.
        robot_reverse: allow teleop to drive backwards.
    """

    walk_speed: float = 0.5  # m/s
    slow_speed: float = 0.2  # m/s
    pad_speed: float = 0.8  # m/s
    deadzone: float = 0.15  # stick fraction
    robot_v: float = 0.3  # m/s
    robot_omega: float = 1.0  # rad/s
    robot_reverse: bool = True


@dataclass
class Pad:
    """One plugged-in gamepad: SDL instance id, name and the last axis and hat values."""

    instance_id: int
    name: str
    device: Any = None
    axes: dict[int, float] = field(default_factory=dict)
    hat: tuple[int, int] = (0, 0)

    def stick(self, deadzone: float, x_axis: int = 0, y_axis: int = 1) -> tuple[float, float]:
        """Stick deflection (x right, y up), radial dead zone rescaled to 0..1; (0, 0) inside."""
        ax, ay = self.axes.get(x_axis, 0.0), -self.axes.get(y_axis, 0.0)
        m = math.hypot(ax, ay)
        if m <= deadzone or m == 0.0:
            return (0.0, 0.0)
        k = min((m - deadzone) / (1.0 - deadzone), 1.0) / m
        return (ax * k, ay * k)


def _open_joystick(device_index: int) -> Any:
    return pygame.joystick.Joystick(device_index)


class InputHub:
    """The one event handler: turns pygame events into actions and keeps the input state."""

    def __init__(
        self,
        config: InputConfig | None = None,
        bindings: Iterable[Binding] = PLAY_BINDINGS,
        joystick_factory: Callable[[int], Any] = _open_joystick,
    ) -> None:
        self.config = config or InputConfig()
        self.bindings = tuple(bindings)
        self.joystick_factory = joystick_factory
        self.held: set[int] = set()
        self.pads: list[Pad] = []
        self.messages: list[str] = []  # device notices for the HUD ("pad X connected")

    # --- events --------------------------------------------------------------------------
    def handle(self, event: pygame.event.Event) -> list[str]:
        """Update the state from one event; return the actions it triggers (often none)."""
        et = event.type
        if et == pygame.KEYDOWN:
            self.held.add(event.key)
            return self._key_actions(event.key)
        if et == pygame.KEYUP:
            self.held.discard(event.key)
        elif et in (pygame.WINDOWFOCUSLOST,):
            self.held.clear()  # a key released in another window would stay stuck
        elif et == pygame.QUIT:
            return [QUIT]
        elif et == pygame.JOYDEVICEADDED:
            self._add_pad(event.device_index)
        elif et == pygame.JOYDEVICEREMOVED:
            self._remove_pad(event.instance_id)
        elif et == pygame.JOYAXISMOTION:
            pad = self._pad(event.instance_id)
            if pad is not None:
                pad.axes[event.axis] = float(event.value)
        elif et == pygame.JOYHATMOTION:
            pad = self._pad(event.instance_id)
            if pad is not None and event.hat == 0:
                pad.hat = (int(event.value[0]), int(event.value[1]))
        elif et == pygame.JOYBUTTONDOWN:
            pad = self._pad(event.instance_id)
            if pad is not None and event.button in PAD_BUTTONS:
                return [PAD_BUTTONS[event.button]]
        return []

    def _key_actions(self, key: int) -> list[str]:
        shift = bool(self.held & set(_SHIFT))
        for b in self.bindings:
            if key in b.keys and (b.shift is None or b.shift == shift):
                return [b.action]
        return []

    def _add_pad(self, device_index: int) -> None:
        try:
            dev = self.joystick_factory(device_index)
            iid, name = int(dev.get_instance_id()), str(dev.get_name())
        except Exception as exc:  # a device that vanished again or cannot be opened
            self.messages.append(f"gamepad {device_index} could not be opened: {exc}")
            return
        if self._pad(iid) is None:
            self.pads.append(Pad(iid, name, dev))
            role = "walks the person" if len(self.pads) == 1 else "drives the robot (teleop)"
            self.messages.append(f"gamepad '{name}' connected: it {role}")

    def _remove_pad(self, instance_id: int) -> None:
        pad = self._pad(instance_id)
        if pad is not None:
            self.pads.remove(pad)
            self.messages.append(f"gamepad '{pad.name}' removed: back to the keyboard")

    def _pad(self, instance_id: int) -> Pad | None:
        return next((p for p in self.pads if p.instance_id == instance_id), None)

    # --- state ---------------------------------------------------------------------------
    def _axis(self, pos: tuple[int, ...], neg: tuple[int, ...]) -> int:
        return int(bool(self.held.intersection(pos))) - int(bool(self.held.intersection(neg)))

    @property
    def person_pad(self) -> Pad | None:
        """The pad that walks the person (the first plugged in), if any."""
        return self.pads[0] if self.pads else None

    @property
    def robot_pad(self) -> Pad | None:
        """The pad that drives the robot (the second plugged in), if any."""
        return self.pads[1] if len(self.pads) > 1 else None

    def keyboard_walk(self) -> HumanCommand:
        """The keyboard's walking velocity, map frame, m/s (diagonals at the same speed)."""
        dx, dy = self._axis(_RIGHT, _LEFT), self._axis(_UP, _DOWN)
        if dx == 0 and dy == 0:
            return HumanCommand(0.0, 0.0)
        slow = bool(self.held.intersection(_SHIFT))
        speed = (self.config.slow_speed if slow else self.config.walk_speed) / math.hypot(dx, dy)
        return HumanCommand(dx * speed, dy * speed)

    def pad_walk(self) -> HumanCommand | None:
        """The person pad's velocity, or None when no pad is deflected."""
        pad = self.person_pad
        if pad is None:
            return None
        sx, sy = pad.stick(self.config.deadzone)
        if (sx, sy) == (0.0, 0.0) and pad.hat != (0, 0):
            hx, hy = pad.hat
            n = math.hypot(hx, hy)
            sx, sy = hx / n, hy / n
        if (sx, sy) == (0.0, 0.0):
            return None
        return HumanCommand(sx * self.config.pad_speed, sy * self.config.pad_speed)

    def human_command(self) -> HumanCommand:
        """What the person asks for now: the pad while it is deflected, else the keyboard."""
        return self.pad_walk() or self.keyboard_walk()

    @property
    def person_source(self) -> str:
        """A label for the HUD: which device walks the person."""
        pad = self.person_pad
        return f"gamepad '{pad.name}'" if pad is not None else "keyboard (WASD / arrows)"

    def robot_command(self) -> RobotCommand:
        """The teleop command: the second pad while deflected, else I/J/K/L."""
        c = self.config
        pad = self.robot_pad
        if pad is not None:
            sx, sy = pad.stick(c.deadzone)
            if (sx, sy) != (0.0, 0.0):
                v = sy * c.robot_v if c.robot_reverse else max(sy, 0.0) * c.robot_v
                return RobotCommand(v, -sx * c.robot_omega)
        fwd = self._axis((K.K_i,), (K.K_k,))
        if not c.robot_reverse:
            fwd = max(fwd, 0)
        return RobotCommand(fwd * c.robot_v, self._axis((K.K_j,), (K.K_l,)) * c.robot_omega)


class HubHuman:
    """The person as a `HumanInput`: reads the hub at every tick the world asks."""

    name = "interactive"
    config = None

    def __init__(self, hub: InputHub) -> None:
        self.hub = hub

    def reset(self, scene: Any, start: str, rng: Any) -> None:
        """Nothing to prepare: the person is whoever holds the keyboard or the pad."""

    def read(self, obs: Observation) -> HumanCommand:
        """The velocity the keyboard or the pad asks for, map frame, m/s."""
        return self.hub.human_command()
