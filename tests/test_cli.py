"""The command line as a user meets it: --help everywhere, a rollout's summary and recording,
the scene list, one clear line and exit code 2 for bad input, and `python main.py` headless."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from agents.recording import load_recording
from sandbox.cli import COMMANDS, main

ROOT = Path(__file__).resolve().parents[1]
SUMMARY_KEYS = {
    "outcome",
    "success",
    "completion_time_s",
    "sim_time_s",
    "wall_time_s",
    "ticks",
    "recording",
}


def needs_world() -> None:
    pytest.importorskip("sandbox.sim_driver")


@pytest.mark.parametrize("argv", [[], *([c] for c in COMMANDS)], ids=["main", *COMMANDS])
def test_help_on_every_command(argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as info:
        main([*argv, "--help"])
    assert info.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith(f"usage: main.py {' '.join(argv)}".rstrip())
    assert "--help" in out


def test_rollout_json_summary_and_recording(recordings_dir: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    needs_world()
    argv = [
        "rollout",
        "--scene",
        "lab",
        "--start",
        "side",
        "--robot",
        "straight",
        "--human",
        "committed:left",
        "--seed",
        "0",
        "--max-time",
        "30",
        "--out",
        str(recordings_dir),
        "--json",
    ]
    assert main(argv) == 0
    out = capsys.readouterr().out.strip().splitlines()
    assert len(out) == 1
    s = json.loads(out[0])
    assert s.keys() >= SUMMARY_KEYS
    assert s["outcome"] in ("goal", "collision", "out_of_bounds", "dropped", "timeout")
    assert s["success"] == (s["outcome"] == "goal")
    assert (s["completion_time_s"] is not None) == s["success"]
    assert 0 < s["sim_time_s"] <= 30 + 1e-9 and s["wall_time_s"] > 0
    assert s["sim_time_s"] == pytest.approx(s["ticks"] / 60)
    run_dir = Path(s["recording"])
    assert run_dir.parent == recordings_dir
    rec = load_recording(run_dir)
    assert len(rec.t) == s["ticks"] + 1  # every tick and the terminal one
    assert rec.outcome is not None and rec.outcome.kind == s["outcome"]
    assert rec.meta["outcome"]["kind"] == s["outcome"] and rec.meta["seed"] == 0
    assert rec.meta["robot"]["spec"] == "straight" and rec.meta["start"] == "side"


def test_rollout_text_summary(recordings_dir: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    needs_world()
    assert main(["rollout", "--max-time", "0.5", "--out", str(recordings_dir)]) == 0
    out = capsys.readouterr().out
    assert out.startswith("timeout at 0.50 s: no outcome within 0.5 s")
    assert "the stick came within" in out and "of the goal" in out  # how close it got
    assert "lab/side, robot icmpc, person population, seed 0: 30 ticks" in out
    assert f"recording: {recordings_dir}" in out


def test_ctrl_c_keeps_the_recording(recordings_dir: Path, capsys, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    needs_world()
    from agents.runner import EpisodeRunner

    step = EpisodeRunner.step

    def interrupted(self: EpisodeRunner):  # type: ignore[no-untyped-def]
        if self._i == 25:
            raise KeyboardInterrupt
        return step(self)

    monkeypatch.setattr(EpisodeRunner, "step", interrupted)
    assert main(["rollout", "--out", str(recordings_dir)]) == 130
    err = capsys.readouterr().err
    assert err.startswith("aborted (Ctrl-C); recording kept: ")
    rec = load_recording(err.split("recording kept: ")[1].strip())
    assert len(rec.t) == 26 and rec.outcome is not None and rec.outcome.kind == "aborted"


def test_scenes_lists_every_scene_and_start(capsys) -> None:  # type: ignore[no-untyped-def]
    assert main(["scenes"]) == 0
    out = capsys.readouterr().out
    for name in ("lab", "two_obstacles", "corridor"):
        assert f"\n{name}: " in f"\n{out}"
    assert out.count("start side") == 3 and "start behind" in out and "start front" in out
    assert out.count("yaw -85.5 to 256.5 deg") == 3  # the Stretch's wrist stops, every scene
    assert main(["scenes", "lab", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["starts"] == ["side", "behind", "front"]


def write(tmp_path: Path, text: str) -> str:
    path = tmp_path / "broken.toml"
    path.write_text(text, encoding="utf-8")
    return str(path)


BAD = [
    (["rollout", "--scene", "labb"], "labb: scene: expected a scene name"),
    (
        ["rollout", "--start", "sdie"],
        "lab.toml: starts: expected one of the starts side, behind, "
        "front, got 'sdie' (did you mean 'side'?)",
    ),
    (["rollout", "--robot", "stpo"], "unknown robot 'stpo' (did you mean 'stop'?); expected one"),
    (["rollout", "--robot", "icmcp"], "unknown robot 'icmcp' (did you mean 'icmpc'?); expected"),
    (["rollout", "--robot", "vanila:paper"], "(did you mean 'vanilla:paper'?); expected one of"),
    (["rollout", "--robot", "x"], "one of: icmpc, icmpc:paper, icmpc:carry, stop, straight"),
    (["rollout", "--robot", "icmpc:papr"], "or icmpc:carry (did you mean 'icmpc:paper'?)"),
    (["rollout", "--human", "nobody"], "unknown human 'nobody'; expected one of: "),
    (["rollout", "--human", "comitted:left"], "(did you mean 'committed:left'?)"),
    (["rollout", "--set", "icmpc.samples"], "--set 'icmpc.samples': expected SECTION.KEY=VALUE"),
    (["rollout", "--set", "loop.control_hz=7"], "loop.control_hz: expected a divisor of the tick"),
    (["rollout", "--set", "loop.nope=1"], "loop.nope: unknown setting; expected one of"),
    (["rollout", "--max-time", "-1"], "argument --max-time: expected a positive number, got '-1'"),
    (["rollout", "--seed", "x"], "argument --seed: expected a non-negative integer, got 'x'"),
    (["rollout", "--config", "/no/such.toml"], "/no/such.toml: no such config file"),
    (["rollout", "--config", str(ROOT / "scenes")], "scenes: expected a TOML file of [section]"),
    (["scenes", "nope"], "nope: scene: expected a scene name"),
    (["rollout", "--human", "committed"], "unknown person 'committed'; expected one of: commit"),
    (["robot", "--driver", "fake", "--speed", "0"], "argument --speed: expected a positive"),
    (["frobnicate"], "argument COMMAND: invalid choice: 'frobnicate'"),
]


@pytest.mark.parametrize(("argv", "message"), BAD, ids=[" ".join(a) for a, _ in BAD])
def test_bad_input_is_one_line_and_exit_code_2(argv: list[str], message: str, capsys) -> None:  # type: ignore[no-untyped-def]
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse's own errors
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("error: "), err
    assert message in err


def test_broken_scene_file_by_path(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    lab = (ROOT / "scenes" / "lab.toml").read_text(encoding="utf-8")
    path = write(tmp_path, lab.replace("size = [0.15, 0.15]", "size = [0.15, -0.15]"))
    assert main(["rollout", "--scene", path, "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err == (
        f"error: {path}: obstacles[0].size: expected [width, height], two positive "
        "numbers (m), got [0.15, -0.15]\n"
    )
    assert main(["scenes", path]) == 2


def run_main(args: list[str], cwd: Path, **env: str) -> subprocess.CompletedProcess[str]:
    base = {
        k: v
        for k, v in os.environ.items()
        if k not in ("DISPLAY", "WAYLAND_DISPLAY", "SDL_VIDEODRIVER")
    }
    return subprocess.run(
        [sys.executable, str(ROOT / "main.py"), *args],
        cwd=cwd,
        env={**base, **env},
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )


def test_no_traceback_from_the_real_entry_point(tmp_path: Path) -> None:
    bad = write(tmp_path, "[goal]\nxy = [0.5,\n")
    for args in (["rollout", "--scene", bad], ["rollout", "--start", "nope"], ["scenes", bad]):
        out = run_main(args, tmp_path)
        assert out.returncode == 2 and "Traceback" not in out.stderr
        assert out.stderr.count("\n") == 1 and out.stderr.startswith("error: ")


def test_main_without_a_display_runs_the_headless_demo(tmp_path: Path) -> None:
    needs_world()
    out = run_main([], tmp_path)
    assert out.returncode == 0, out.stderr
    assert "headless demo" in out.stdout and "Traceback" not in out.stderr
    runs = sorted((tmp_path / "recordings").iterdir())
    assert len(runs) == 6  # three starts, IC-MPC and Vanilla-MPC each
    assert "6 recordings" in out.stdout and "under recordings/" in out.stdout
    robots = set()
    for run in runs:
        rec = load_recording(run)
        assert rec.outcome is not None and rec.meta["scene"]["name"] == "lab"
        robots.add(rec.meta["robot"]["spec"])
    assert robots == {"icmpc", "vanilla"}
    lines = [ln for ln in out.stdout.splitlines() if "person keeps" in ln]
    assert len(lines) == 6 and all("passed" in ln and "settled" in ln for ln in lines)
    assert {load_recording(r).meta["start"] for r in runs} == {"side", "behind", "front"}


def test_an_unknown_settings_section_is_refused_with_a_suggestion(tmp_path):
    import contextlib
    import io

    from sandbox.cli import main

    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        rc = main(["rollout", "--set", "icmpx.samples=10", "--out", str(tmp_path)])
    assert rc == 2
    assert "icmpx: unknown settings section" in err.getvalue()
    assert "did you mean 'icmpc'" in err.getvalue()
    assert not any(tmp_path.iterdir()), "nothing is recorded for a refused command"


@pytest.mark.parametrize(
    ("setting", "message"),
    [
        ("icmpc.samples=abc", "icmpc.samples: expected an integer, got 'abc'"),
        ("stretch.tick_hz=0", "stretch: tick_hz: expected a positive rate in Hz"),
        ("committed.preferred_speed=-1", "committed: preferred_speed: expected a positive number"),
        ("mocap.robot_bdy=x", "mocap.robot_bdy: unknown setting"),
    ],
)
def test_a_bad_value_is_refused_even_in_a_section_this_run_does_not_use(
    tmp_path, capsys, setting, message
):
    from sandbox.cli import main

    # the robot is `stop` and the person responsive: none of these sections is read by the run
    rc = main(
        [
            "rollout",
            "--robot",
            "stop",
            "--human",
            "responsive",
            "--set",
            setting,
            "--out",
            str(tmp_path),
        ]
    )
    assert rc == 2 and message in capsys.readouterr().err
    assert not any(tmp_path.iterdir()), "nothing is recorded for a refused command"


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (
            ["study", "--robots", "stop", "--participants", "1", "--out", "FILE"],
            "--out FILE: expected a folder for recordings, not a file",
        ),
        (
            ["pilot", "--study", "paper2", "--participant", "P1", "--auto", "--out", "FILE"],
            "--out FILE: expected a folder for recordings, not a file",
        ),
        (["rollout", "--jobs", "-1"], "argument --jobs: expected a number of worker processes"),
        (["play", "--frames", "2", "--fps", "0"], "argument --fps: expected a whole number >= 1"),
    ],
)
def test_bad_folders_and_rates_are_refused_in_one_line(tmp_path, capsys, argv, message):
    from sandbox.cli import main

    file = tmp_path / "a file"
    file.write_text("keep me\n")
    argv = [str(file) if a == "FILE" else a for a in argv]
    try:
        rc = main(argv)
    except SystemExit as exc:  # argparse's own refusals exit from inside the parser
        rc = exc.code
    assert rc == 2
    err = capsys.readouterr().err
    assert message.replace("FILE", str(file)) in err and "Traceback" not in err
    assert file.read_text() == "keep me\n"


def test_analyze_refuses_a_folder_without_a_study_before_writing_anything(tmp_path, capsys):
    from sandbox.cli import main

    out = tmp_path / "report"
    assert main(["analyze", str(tmp_path / "no study here"), "--out", str(out)]) == 2
    assert "expected a study folder" in capsys.readouterr().err and not out.exists()


def test_a_config_file_that_is_not_text_is_one_line(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    path = tmp_path / "settings.toml"
    path.write_bytes(b"\xff\xfe[icmpc]")
    assert main(["rollout", "--config", str(path), "--out", str(tmp_path)]) == 2
    assert capsys.readouterr().err == f"error: {path}: expected a UTF-8 TOML text file\n"


def test_files_that_are_not_what_a_command_reads_are_one_line(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    binary = tmp_path / "binary.toml"
    binary.write_bytes(b"\xff\xfe\x00")
    study = tmp_path / "study"
    (study / "P1").mkdir(parents=True)
    (study / "P1" / "session.json").write_bytes(b"\xff")
    cases = [
        (
            [
                "pilot",
                "--study",
                str(binary),
                "--participant",
                "P1",
                "--auto",
                "--out",
                str(tmp_path / "out"),
            ],
            "expected a study file in UTF-8 text",
        ),
        (["check", str(binary)], "no meta.json (not a run directory)"),
        (
            ["rollout", "--human", f"replay:{binary}", "--out", str(tmp_path / "out")],
            "missing (not a complete run directory)",
        ),
        (["analyze", str(study)], "session.json: file: expected a session file in JSON"),
    ]
    for argv, message in cases:
        assert main(argv) == 2, argv
        err = capsys.readouterr().err
        assert err.startswith("error: ") and err.count("\n") == 1 and message in err, err


def test_a_session_without_its_copy_of_the_study_cannot_resume(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "rec"
    short = tmp_path / "short.toml"
    short.write_text('max_time = 0.5\n[practice]\nrounds = 0\n[conditions.a]\nrobot = "stop"\n')
    argv = ["pilot", "--study", str(short), "--participant", "P1", "--auto", "--out", str(out)]
    assert main(argv) == 0
    capsys.readouterr()
    (out / "short" / "P1" / "study.toml").unlink()
    assert main([*argv, "--resume"]) == 2
    assert (
        "study.toml: file: missing; a session resumes from its own copy" in capsys.readouterr().err
    )


def test_a_robot_that_refuses_the_scene_stops_a_batch_or_a_pilot_before_it_starts(
    tmp_path: Path,
    capsys,  # type: ignore[no-untyped-def]
) -> None:
    batch = [
        "rollout",
        "--robot",
        "icmpc",
        "--scene",
        "two_obstacles",
        "--trials",
        "3",
        "--out",
        str(tmp_path / "rec"),
    ]
    assert main(batch) == 2
    assert "the reference profile models one obstacle" in capsys.readouterr().err
    assert not any((tmp_path / "rec").iterdir())
    study = tmp_path / "two.toml"
    study.write_text(
        'scene = "two_obstacles"\n[practice]\nrounds = 0\n[conditions.a]\nrobot = "icmpc"\n'
    )
    out = tmp_path / "pilot"
    pilot = ["pilot", "--study", str(study), "--participant", "P1", "--auto", "--out", str(out)]
    assert main(pilot) == 2
    err = capsys.readouterr().err
    assert "two.toml: conditions.a.robot: icmpc: the reference profile" in err
    assert not out.exists()  # no session was created


@pytest.mark.parametrize(
    ("text", "problem"),
    [
        ("[]", "(document): expected a JSON object, got []"),
        ("{}", "participant: expected the participant ID (the key is missing)"),
        (
            '{"participant": "P1", "k": 0, "status": "x", "order": [], "conditions": {},'
            ' "plan": [], "trials": [5], "questionnaires": [], "events": []}',
            "trials[0]: expected an object, got 5",
        ),
    ],
)
def test_a_session_file_of_another_shape_is_named_by_resume_and_analyze(
    tmp_path: Path,
    capsys,
    text: str,
    problem: str,  # type: ignore[no-untyped-def]
) -> None:
    short = tmp_path / "short.toml"
    short.write_text('max_time = 0.5\n[practice]\nrounds = 0\n[conditions.a]\nrobot = "stop"\n')
    out = tmp_path / "rec"
    argv = ["pilot", "--study", str(short), "--participant", "P1", "--auto", "--out", str(out)]
    assert main(argv) == 0
    capsys.readouterr()
    session = out / "short" / "P1" / "session.json"
    session.write_text(text, encoding="utf-8")
    for command in ([*argv, "--resume"], ["analyze", str(out / "short")]):
        assert main(command) == 2
        assert capsys.readouterr().err == f"error: {session}: {problem}\n"


def test_the_rollout_summary_names_what_stopped_the_robot() -> None:
    from sandbox.cli.rollout import describe

    s = {
        "outcome": "timeout",
        "cause": "no outcome within 1 s",
        "scene": "lab",
        "start": "side",
        "robot": "icmpc",
        "human": "committed:left",
        "seed": 0,
        "ticks": 60,
        "sim_time_s": 1.0,
        "wall_time_s": 0.1,
        "recording": None,
    }
    s["faults"] = {"agent_error": {"events": 15, "first": "MemoryError: Unable to allocate"}}
    lines = describe(s, 1.0).splitlines()
    assert lines[2] == "  agent_error: 15 event(s), the first: MemoryError: Unable to allocate"
    assert lines[-1] == "  recording: none"


def test_motion_capture_that_does_not_answer_is_one_line(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    pytest.importorskip("natnet")
    argv = [
        "rollout",
        "--human",
        "tracked:natnet://127.0.0.1:1510",
        "--set",
        "mocap.ready_timeout=0.3",
        "--max-time",
        "1",
        "--out",
        str(tmp_path),
    ]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: natnet://127.0.0.1:1510: no NatNet server answered") and (
        err.count("\n") == 1
    ), err
