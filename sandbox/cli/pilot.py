"""`main.py pilot`: run one participant through a study's protocol, in a window or `--auto`."""

from __future__ import annotations

import argparse
from pathlib import Path

HELP = "run one participant through a study protocol (window, or --auto with a simulated person)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Add the pilot arguments."""
    p.add_argument(
        "--study", default="paper", help="study name (studies/NAME.toml) or path (default: paper)"
    )
    p.add_argument(
        "--participant", required=True, help="participant ID ending in a number, e.g. P07"
    )
    p.add_argument("--resume", action="store_true", help="continue this participant's session")
    p.add_argument(
        "--auto",
        action="store_true",
        help="headless: a simulated participant and seeded random answers",
    )
    p.add_argument("--out", default="recordings", help="recordings root (default: recordings/)")
    p.add_argument("--fullscreen", action="store_true", help="open the window full screen")
    p.add_argument(
        "--size", default="1100x760", help="window size WxH in pixels (default 1100x760)"
    )


def _size(text: str) -> tuple[int, int]:
    from sandbox.cli.common import UsageError

    try:
        w, h = (int(v) for v in text.lower().split("x"))
        if w < 320 or h < 240:
            raise ValueError
    except ValueError:
        raise UsageError(
            f"--size {text!r}: expected WIDTHxHEIGHT in pixels, at least 320x240"
        ) from None
    return w, h


def open_session(args: argparse.Namespace):  # type: ignore[no-untyped-def]
    """Create or resume the session the arguments name; raises UsageError or StudyError."""
    from sandbox.cli.common import UsageError, recordings_folder
    from sandbox.pilot.session import Session, SessionError, check_name
    from sandbox.pilot.study_file import check_settings, load_study, study_path

    try:
        check_name(args.participant, "participant")
        name = check_name(study_path(args.study).stem, "study name")
        if args.resume:
            session = Session.resume(args.out, name, args.participant)
            current = study_path(args.study)
            if current.is_file() and current.read_text(encoding="utf-8") != session.study.text:
                print(
                    f"note: {current} changed since this session began; the session follows "
                    f"its own copy, {session.folder / 'study.toml'}"
                )
            return session
        study = load_study(args.study)
        check_settings(study)
        recordings_folder(args.out)
        return Session.create(args.out, study, args.participant, auto=args.auto)
    except SessionError as exc:
        raise UsageError(str(exc)) from None


def run(args: argparse.Namespace) -> int:
    """Run the session until it completes or the experimenter quits (0), or Ctrl-C (130)."""
    from sandbox.cli.common import UsageError
    from sandbox.cli.default import has_display
    from sandbox.pilot.run import run_auto

    if not args.auto and not has_display():
        raise UsageError(
            "no display for the pilot window: run it where there is a screen, or "
            "use --auto for a simulated participant"
        )
    session = open_session(args)
    where = session.folder
    step = session.next_step()
    todo = sum(not session.step_done(s) for s in session.steps)
    print(
        f"{session.study.name} / {session.data['participant']}: order "
        f"{' -> '.join(session.data['order'])}; {todo} of {len(session.steps)} steps to go"
        + (f", from step {step.index}" if step is not None and args.resume else "")
    )
    try:
        if args.auto:
            run_auto(session)
        else:
            from sandbox.ui.pilot import run_window

            run_window(session, size=_size(args.size), fullscreen=args.fullscreen)
    except KeyboardInterrupt:
        session.finish("stopped")
        print(f"stopped; continue with --resume. Session: {Path(where) / 'session.json'}")
        return 130
    status = session.data["status"]
    print(f"session {status}: {Path(where) / 'session.json'}")
    if status != "complete":
        print("continue it with the same command and --resume")
    return 0
