"""The guided tour (`main.py demo`): scripted trials with a simulated person and captions that
explain the prior, the likelihood, the entropy and why IC-MPC differs from Vanilla-MPC. Each
page names the trial it runs and the overlays it shows; the last page hands the controls over.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Page:
    """One page of the tour.

    Attributes:
        title, body: the caption.
        robot, human, start: the trial the page runs (human "keyboard" = the viewer).
        belief, planner: overlays on; model: strategy index of the model overlay, or None.
        slowmo: playback speed (1 = real time).
        tuning: the live tuning panel on.
        compare: a second controller run beside `robot` at the same time, with the same
            person, start and seed (the world view splits in two halves).

    Each page's trial waits at its start until Space (or, on the last page, the viewer's first
    move), runs once and stays at its end: the teacher controls time (Space, `.`, Z, R).
    """

    title: str
    body: str
    robot: str = "icmpc"
    human: str = "committed:left"
    start: str = "behind"
    belief: bool = True
    planner: bool = False
    model: int | None = None
    slowmo: float = 1.0
    tuning: bool = False
    compare: str | None = None


def vrnn_available() -> bool:
    """True when the VRNN's checkpoint is found (`COTRANSPORT_VRNN_CHECKPOINT`, or the
    `vrnn.checkpoint` default): the demo's VRNN page then runs the VRNN."""
    from agents.config import ConfigError
    from agents.vrnn.settings import VrnnConfig, checkpoint_path

    try:
        path, _ = checkpoint_path(VrnnConfig())
    except ConfigError:
        return False
    return path.is_file()


VRNN_BODY = (
    "The paper's third robot: a network (VRNN, Ng et al. 2023) trained on people carrying "
    "together in a 2-D game samples 16 futures of the stick from its last 2 s (pale lines) "
    "and keeps the best-scoring one (brown), which the robot's MPPI then follows. It models "
    "no belief and gives no signal: the chosen path can flip side from one plan to the next "
    "as the samples change, and nothing in its cost keeps the robot itself off the box. In "
    "the study it was the fastest when it worked and succeeded half as often; people called "
    "it unpredictable."
)


def vrnn_page() -> Page:
    """The VRNN page: the VRNN when its checkpoint is found, else a still robot and a caption
    saying how to show it."""
    if vrnn_available():
        return Page(
            "7/9  VRNN: a learned path, no conversation",
            VRNN_BODY,
            robot="vrnn",
            human="responsive",
            start="side",
            belief=False,
            planner=True,
        )
    missing = (
        " (This page runs the VRNN when the authors' checkpoint is found: set "
        "COTRANSPORT_VRNN_CHECKPOINT=PATH/model.ckpt, see the README. Here the robot stands "
        "still.)"
    )
    return Page(
        "7/9  VRNN: a learned path, no conversation",
        VRNN_BODY + missing,
        robot="stop",
        human="committed:left",
        start="side",
        belief=False,
    )


PAGES: tuple[Page, ...] = (
    Page(
        "1/9  Carrying a stick together",
        "A person (pink) and a Hello Robot Stretch (dark, yellow nose) carry a stick (orange) to "
        "the green goal. A box (red) stands in the way. They can pass it on the LEFT (blue, the "
        "+x side) or on the RIGHT (orange). Nobody says which: the robot has to read it from how "
        "the stick moves. Here the person has decided to go LEFT.",
        belief=False,
    ),
    Page(
        "2/9  The prior: where the stick is",
        "The colour map is the prior P(LEFT | p): how likely LEFT is, judged only from where the "
        "stick's centre p is (the key at the top left). Straight behind the box both sides are "
        "equally likely (mid blue); once the stick is beside the box, the side it is on is "
        "certain: deep blue beside its LEFT, white beside its RIGHT (LEFT impossible there).",
        model=0,
    ),
    Page(
        "3/9  The likelihood: how the stick moves",
        "The arrows show the most likely way to move at each spot if the team goes LEFT: veer "
        "past the box on its left, then head for the goal. Moving along an arrow is evidence for "
        "LEFT. Multiplying prior and likelihood of both partners' motions gives the posterior, "
        "the bar in the panel. Press 3 to see the RIGHT model.",
        model=0,
    ),
    Page(
        "4/9  Entropy: how unsure the robot is",
        "Entropy measures the uncertainty of the belief in bits: 1 bit is a coin flip, 0 bits "
        "is certainty. The trace in the panel scrolls with time. Watch it fall as the team "
        "commits to a side and passes the box.",
    ),
    Page(
        "5/9  Vanilla-MPC: avoid the box, reach the goal",
        "Vanilla-MPC plans with two costs only: keep clear of the box and end near the goal. "
        "Grey and green lines are sampled plans (green = cheap), black is the chosen plan, the "
        "dotted line is the person's predicted path (a dot per plan step). It heads straight "
        "for the goal and leaves the side open until the box forces a choice.",
        robot="vanilla",
        planner=True,
    ),
    Page(
        "6/9  IC-MPC and Vanilla-MPC side by side",
        "Two teams at once, with the same undecided partner (a simulated person who watches the "
        "robot and commits once it is confident), start and seed. IC-MPC (left half) adds the "
        "belief's entropy to the cost of every plan, so it steps to one side early and its "
        "partner follows: its entropy trace (black) falls while Vanilla-MPC's (purple) stays "
        "near 1 bit. This is implicit communication: the motion says where the team goes.",
        robot="icmpc",
        human="responsive",
        start="side",
        compare="vanilla",
    ),
    vrnn_page(),
    Page(
        "8/9  Tuning the robot",
        "The Live tuning section of the panel (4 hides it) lists the planner's parameters: T "
        "picks one, - and + change it. A larger w_ent makes the robot commit earlier, a larger "
        "w_obs or clearance keeps it further from the box, more samples K give smoother plans. "
        "Changes apply at the next plan and are recorded, so the run can be re-simulated.",
        robot="icmpc",
        human="committed:left",
        start="side",
        planner=True,
        tuning=True,
    ),
    Page(
        "9/9  Your turn",
        "You are the person now: W A S D or the arrow keys walk (Shift: slowly), or use a "
        "gamepad. The robot runs IC-MPC. C switches its controller, N the start, R resets, "
        "H lists every key. Press Enter to close this caption.",
        robot="icmpc",
        human="keyboard",
        planner=True,
        tuning=True,
    ),
)


class Tour:
    """The page cursor; `finished` once the viewer has closed the last caption."""

    def __init__(self, pages: tuple[Page, ...] = PAGES) -> None:
        self.pages, self.index, self.finished = pages, 0, False

    @property
    def page(self) -> Page:
        """The current page."""
        return self.pages[self.index]

    def advance(self) -> bool:
        """Next page; True when the page changed (False at the end, which finishes the tour)."""
        if self.index + 1 < len(self.pages):
            self.index += 1
            return True
        self.finished = True
        return False

    def back(self) -> bool:
        """Previous page; True when the page changed."""
        if self.index > 0 and not self.finished:
            self.index -= 1
            return True
        return False
