"""A tiny simulated study end to end: plan, counterbalancing, report, resume, batch rollouts."""

from __future__ import annotations

import json
from pathlib import Path

from sandbox.analysis.design import condition_order, trial_seed
from sandbox.cli import main
from sandbox.simstudy.study import StudyConfig, plan_trials

ARGS = [
    "study",
    "--robots",
    "straight,stop",
    "--participants",
    "2",
    "--max-time",
    "3",
    "--seed",
    "5",
    "--jobs",
    "1",
    "--quiet",
]


def test_the_plan_counterbalances_and_pairs_seeds() -> None:
    cfg = StudyConfig(robots=("a", "b", "c"), participants=7, seed=1)
    trials = plan_trials(cfg, ("side", "behind", "front"))
    assert len(trials) == 7 * 3 * 3
    orders = [condition_order(cfg.robots, k) for k in range(6)]
    assert len(set(orders)) == 6 and condition_order(cfg.robots, 6) == orders[0]
    p3 = [t for t in trials if t.participant == 3]
    assert [t.robot for t in p3] == [r for r in orders[3] for _ in range(3)]
    assert [t.start for t in p3] == ["side", "behind", "front"] * 3
    assert [t.position for t in p3] == list(range(9))
    for start_index, start in enumerate(("side", "behind", "front")):
        seeds = {t.seed for t in p3 if t.start == start}
        assert seeds == {trial_seed(1, 3, start_index)}  # same person-day in every condition
    assert len({t.seed for t in trials}) == 7 * 3


def test_a_tiny_study_runs_reports_and_resumes(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "study"
    assert main([*ARGS, "--out", str(out)]) == 0
    plan = json.loads((out / "plan.json").read_text())
    assert len(plan["trials"]) == 12
    assert [t["robot"] for t in plan["trials"] if t["participant"] == 1][:3] == ["stop"] * 3
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary["conditions"]) == {"straight", "stop"}
    assert summary["conditions"]["stop"]["trials"] == 6
    assert summary["timing"]["trials_run"] == 12
    assert summary["tests"]["completion_time_s"]["friedman"]["df"] == 1
    report = (out / "report.md").read_text()
    assert "| Success rate (%) ↑ |" in report and "Wilcoxon" in report
    assert (out / "trajectories.png").stat().st_size > 1000
    assert (out / "entropy.png").stat().st_size > 1000
    for t in plan["trials"]:
        meta = json.loads((out / "trials" / t["key"] / "meta.json").read_text())
        assert meta["outcome"]["kind"] == "timeout" and meta["seed"] == t["seed"]
        assert meta["human"]["config"]["index"] == t["participant"]

    # Interrupt one trial: its meta.json loses the outcome (as after a crash mid-trial).
    victim = out / "trials" / plan["trials"][4]["key"]
    ticks_before = (victim / "ticks.jsonl").read_text()
    meta = json.loads((victim / "meta.json").read_text())
    meta.pop("outcome")
    (victim / "meta.json").write_text(json.dumps(meta))
    capsys.readouterr()
    assert main([*ARGS, "--out", str(out)]) == 2  # refuses to overwrite without --resume
    assert "--resume" in capsys.readouterr().err
    assert main([*ARGS, "--out", str(out), "--resume"]) == 0
    again = json.loads((out / "summary.json").read_text())
    assert again["timing"]["trials_run"] == 1 and again["timing"]["trials_skipped"] == 11
    assert (victim / "ticks.jsonl").read_text() == ticks_before  # rerun from the same seed
    assert len(list((out / "trials" / "_interrupted").iterdir())) == 1
    assert _without_timing(again) == _without_timing(summary)
    assert main([*ARGS[:4], "3", *ARGS[5:], "--out", str(out), "--resume"]) == 2  # other args


def test_a_bad_setting_stops_the_study_before_any_trial(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    for setting, expected in (
        ("committed.nope=1", "committed.nope: unknown setting"),
        ("committed.preferred_speed=0.6", "population.speed"),  # drawn for each participant
        ("world.person_max_force=-1", "person_max_force"),
    ):
        out = tmp_path / setting.split("=")[0]
        capsys.readouterr()
        assert main([*ARGS, "--out", str(out), "--set", setting]) == 2
        err = capsys.readouterr().err
        assert expected in err and len(err.strip().splitlines()) == 1, err
        assert not out.exists()  # nothing planned, nothing recorded
    # a robot that refuses the scene only says so when its trial starts: that too comes first
    out = tmp_path / "two"
    argv = ["study", "--robots", "icmpc", "--scene", "two_obstacles", "--participants", "1"]
    assert main([*argv, "--out", str(out)]) == 2
    assert "the reference profile models one obstacle" in capsys.readouterr().err
    assert not out.exists()


def _without_timing(summary: dict) -> list[dict]:
    return [{k: v for k, v in t.items() if k != "wall_time_s"} for t in summary["trials"]]


def test_rollout_batch_on_two_jobs_prints_one_json_object_per_trial(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    args = [
        "rollout",
        "--robot",
        "straight",
        "--human",
        "committed:left",
        "--max-time",
        "2",
        "--trials",
        "3",
        "--jobs",
        "2",
        "--seed",
        "10",
        "--json",
        "--out",
        str(tmp_path),
    ]
    assert main(args) == 0
    captured = capsys.readouterr()
    rows = [json.loads(line) for line in captured.out.splitlines()]
    assert sorted(r["seed"] for r in rows) == [10, 11, 12]
    assert all(r["outcome"] == "timeout" and "accel_mps2" in r for r in rows)
    assert "3 trials on 2 job(s)" in captured.err
    single = [
        "rollout",
        "--robot",
        "straight",
        "--human",
        "committed:left",
        "--max-time",
        "2",
        "--seed",
        "11",
        "--json",
        "--out",
        str(tmp_path / "one"),
    ]
    assert main(single) == 0
    one = json.loads(capsys.readouterr().out)
    batch_11 = next(r for r in rows if r["seed"] == 11)
    a = (Path(batch_11["recording"]) / "ticks.jsonl").read_text()
    assert a == (Path(one["recording"]) / "ticks.jsonl").read_text()


def test_a_plan_that_is_not_a_study_plan_is_one_line_on_resume(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "s"
    assert main([*ARGS, "--out", str(out)]) == 0
    capsys.readouterr()
    for text in ("[]", '{"config": {"scene": "lab"}}', '{"broken'):
        (out / "plan.json").write_text(text, encoding="utf-8")
        assert main([*ARGS, "--out", str(out), "--resume"]) == 2
        err = capsys.readouterr().err
        assert err.startswith(f"error: {out / 'plan.json'}: "), err
        assert ": (document): expected" in err or ": file: expected JSON" in err, err
        assert len(err.splitlines()) == 1, err
