"""Parameter sweeps: the grid's cells, trials.csv, shared trials, resume, and refusals."""

from __future__ import annotations

import csv
import io
import json
import sys
from pathlib import Path

import pytest

from sandbox.cli import main
from sandbox.simstudy.progress import Progress

SWEEP = [
    "sweep",
    "--robots",
    "straight,stop",
    "--participants",
    "1",
    "--seeds",
    "0-1",
    "--max-time",
    "2",
    "--grid",
    "straight.max_speed=0.2,0.3",
    "--jobs",
    "1",
    "--quiet",
]
WALL_CLOCK = ("wall_time_s", "plan_ms_median", "plan_ms_p99", "deadline_misses")


def rows_of(out: Path) -> list[dict[str, str]]:
    """trials.csv without its wall-clock columns."""
    with open(out / "trials.csv", newline="", encoding="utf-8") as fh:
        return [{k: v for k, v in r.items() if k not in WALL_CLOCK} for r in csv.DictReader(fh)]


@pytest.fixture(scope="module")
def swept(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One finished tiny sweep: 2 cells x 2 seeds x (1 participant x 2 robots x 3 starts)."""
    out = tmp_path_factory.mktemp("sweep") / "s"
    assert main([*SWEEP, "--out", str(out)]) == 0
    return out


def test_every_cell_is_a_full_study_with_common_random_numbers(swept: Path) -> None:
    rows = rows_of(swept)
    assert len(rows) == 2 * 2 * 6
    cells = sorted({r["cell"] for r in rows})
    assert cells == ["c00_max_speed-0.2", "c01_max_speed-0.3"]
    assert {r["straight.max_speed"] for r in rows} == {"0.2", "0.3"}
    for cell in cells:
        mine = [r for r in rows if r["cell"] == cell]
        assert sorted(r["key"] for r in mine if r["study_seed"] == "0") == sorted(
            r["key"] for r in mine if r["study_seed"] == "1"
        )
    # the same trial seeds in every cell, and for both robots (the same person-day)
    seeds = {(r["cell"], r["study_seed"], r["robot"], r["start"]): r["seed"] for r in rows}
    for (_cell, study_seed, _robot, start), seed in seeds.items():
        assert seeds[(cells[0], study_seed, "stop", start)] == seed
    assert len({r["seed"] for r in rows}) == 2 * 3  # two seeds' participants, three starts
    for r in rows:
        meta = json.loads((swept / r["recording"] / "meta.json").read_text())
        assert meta["seed"] == int(r["seed"]) and meta["outcome"]["kind"] == r["outcome"]
        speed = meta["robot"]["config"].get("max_speed")
        assert r["robot"] == "stop" or speed == float(r["straight.max_speed"])
    header = (swept / "trials.csv").read_text().splitlines()[0].split(",")
    assert {"accel_mps2", "entropy_mean_bits", "clearance_stick_m", "completion_time_s"} <= set(
        header
    )


def test_a_trial_the_grid_does_not_reach_runs_once_and_every_cell_has_it(swept: Path) -> None:
    rows = rows_of(swept)
    stop = [r for r in rows if r["robot"] == "stop"]
    straight = [r for r in rows if r["robot"] == "straight"]
    assert {r["shared"] for r in stop} == {"2"} and {r["shared"] for r in straight} == {"1"}
    summary = json.loads((swept / "summary.json").read_text())
    assert summary["trials"] == 24 and summary["distinct_trials"] == 18
    for a in stop:
        same = [b for b in stop if (b["study_seed"], b["key"]) == (a["study_seed"], a["key"])]
        twin = next(b for b in same if b["cell"] != a["cell"])
        for name in ("meta.json", "ticks.jsonl"):
            assert (swept / a["recording"] / name).read_bytes() == (
                swept / twin["recording"] / name
            ).read_bytes()
        meta = json.loads((swept / a["recording"] / "meta.json").read_text())
        assert "straight" not in meta["overrides"]  # a robot's recording holds its own settings


def test_the_report_has_a_table_and_a_figure_per_metric(swept: Path) -> None:
    md = (swept / "sweep.md").read_text()
    for title, png in (
        ("Success rate", "success.png"),
        ("Completion time", "completion_time.png"),
        ("Acceleration", "acceleration.png"),
        ("Mean entropy", "entropy.png"),
    ):
        assert f"## {title}" in md and f"]({png})" in md
        assert (swept / png).stat().st_size > 1000
    assert "Student-t" in md and "| c01_max_speed-0.3 | 0.3 |" in md
    cell = json.loads((swept / "summary.json").read_text())["cells"][0]
    assert cell["conditions"]["stop"]["success"]["n"] == 2  # 1 participant x 2 seeds


def test_resume_after_a_kill_runs_only_what_was_lost(swept: Path, tmp_path: Path) -> None:
    import shutil

    out = tmp_path / "s"
    shutil.copytree(swept, out)
    lines = (out / "trials.csv").read_text().splitlines(keepends=True)
    # killed while writing: 15 rows kept, the 16th cut in half, the rest never written
    (out / "trials.csv").write_text("".join(lines[:16]) + lines[16][:20])
    lost = [r["recording"] for r in list(csv.DictReader(io.StringIO("".join(lines))))[15:]]
    victim = out / lost[0]
    meta = json.loads((victim / "meta.json").read_text())
    meta.pop("outcome")  # cut short mid-trial
    (victim / "meta.json").write_text(json.dumps(meta))
    assert main([*SWEEP, "--out", str(out), "--resume"]) == 0
    assert rows_of(out) == rows_of(swept)
    summary = json.loads((out / "summary.json").read_text())
    assert 0 < summary["timing"]["trials_run"] < summary["distinct_trials"]
    assert any(victim.parent.joinpath("_interrupted").iterdir())
    assert main([*SWEEP, "--out", str(out), "--resume"]) == 0  # nothing left: runs nothing
    assert json.loads((out / "summary.json").read_text())["timing"]["trials_run"] == 0


def test_a_folder_of_another_sweep_is_refused_naming_what_differs(
    swept: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    before = (swept / "trials.csv").read_bytes()
    other = [*SWEEP[:4], "2", *SWEEP[5:]]
    other[other.index("straight.max_speed=0.2,0.3")] = "straight.max_speed=0.2,0.25"
    assert main([*other, "--out", str(swept), "--resume"]) == 2
    err = capsys.readouterr().err
    assert "participants" in err and "grid straight.max_speed" in err and "another sweep" in err
    assert len(err.strip().splitlines()) == 1
    assert main([*SWEEP, "--out", str(swept)]) == 2  # no --resume: refused, not overwritten
    assert "--resume" in capsys.readouterr().err
    assert (swept / "trials.csv").read_bytes() == before


def test_a_study_folder_or_an_empty_one_is_not_a_sweep_to_resume(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    study = tmp_path / "study"
    argv = ["study", "--robots", "stop", "--participants", "1", "--max-time", "1", "--quiet"]
    assert main([*argv, "--jobs", "1", "--out", str(study)]) == 0
    capsys.readouterr()
    assert main([*SWEEP, "--out", str(study), "--resume"]) == 2
    assert "holds a study (plan.json), not a sweep" in capsys.readouterr().err
    assert main([*SWEEP, "--out", str(tmp_path / "none"), "--resume"]) == 2
    assert "no sweep to resume here" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("grid", "expected"),
    [
        ("icmpx.w_ent=0,1", "--grid: icmpx.w_ent: expected a settings section"),
        ("icmpc.w_entt=0,1", "icmpc.w_entt: unknown setting"),
        ("icmpc.w_ent=0,abc", "icmpc.w_ent: expected a finite number, got 'abc'"),
        ("icmpc.w_ent=", "--grid: icmpc.w_ent: expected a non-empty list of values"),
        ("icmpc.w_ent=1,1", "icmpc.w_ent: expected each value once"),
        ("vanilla.w_ent=0,1", "vanilla.w_ent: Vanilla-MPC has no entropy term"),
        ("population.p_committed=0.5,0.95", "population.p_committed=0.95"),
        ("straight.max_speed=0.1", "straight.max_speed: no condition reads the straight section"),
        ("population.seed=1,2", "population.seed: the population's seed is the study seed"),
        ("icmpc", "--grid: icmpc: expected SECTION.KEY=V1,V2"),
    ],
)
def test_a_bad_grid_is_refused_before_anything_runs(
    grid: str, expected: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "never"
    argv = ["sweep", "--robots", "icmpc,vanilla", "--participants", "1", "--grid", grid]
    assert main([*argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert expected in err and len(err.strip().splitlines()) == 1, err
    assert not out.exists()


def test_a_sweep_file_gives_the_same_sweep_and_names_its_mistakes(
    swept: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    file = tmp_path / "sweep.toml"
    file.write_text(
        'robots = ["straight", "stop"]\nparticipants = 1\nseeds = "0-1"\nmax_time = 2.0\n'
        "[grid]\nstraight.max_speed = [0.2, 0.3]\n"
    )
    out = tmp_path / "from_file"
    assert main(["sweep", "--sweep", str(file), "--out", str(out), "--jobs", "1", "--quiet"]) == 0
    recorded = json.loads((out / "sweep.json").read_text())["config"]
    assert recorded == json.loads((swept / "sweep.json").read_text())["config"]
    assert rows_of(out) == rows_of(swept)
    robots = 'robots = ["straight", "stop"]\n'
    for text, expected in (
        ("[grid]\nstraight.max_speed = []\n", "grid.straight.max_speed: expected a non-empty list"),
        ("[grid]\nstraight.max_speed = 0.2\n", "grid.straight.max_speed: expected a non-empty"),
        ("[grid]\nstraight.max_speed = ['fast']\n", "straight.max_speed: expected a finite"),
        ("participant = 2\n", "participant: expected one of the known"),
        ("seeds = '4-1'\n", "seeds: expected seeds >= 0"),
        ("[settings.icmpx]\nsamples = 2\n", "icmpx: unknown settings section"),
    ):
        file.write_text(robots + text)
        capsys.readouterr()
        assert main(["sweep", "--sweep", str(file), "--out", str(tmp_path / "x")]) == 2
        err = capsys.readouterr().err
        assert expected in err and str(file) in err and len(err.strip().splitlines()) == 1, err
        assert not (tmp_path / "x").exists()


def test_without_ray_the_ray_engine_is_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)  # as if it were not installed
    out = tmp_path / "r"
    assert main([*SWEEP, "--out", str(out), "--engine", "ray"]) == 2
    err = capsys.readouterr().err
    assert "Ray is not installed" in err and "[ray]" in err and len(err.splitlines()) == 1
    assert not out.exists()
    argv = ["rollout", "--trials", "2", "--engine", "ray", "--address", "127.0.0.1:1"]
    monkeypatch.delitem(sys.modules, "ray")
    assert main([*argv, "--out", str(out)]) == 2  # nothing listens there: refused at once
    assert "--address 127.0.0.1:1: no Ray cluster answers there" in capsys.readouterr().err


def test_the_progress_line_says_done_rate_time_left_and_failures() -> None:
    stream = io.StringIO()
    bar = Progress(20, stream)
    for i in range(20):
        bar.update({"outcome": "error" if i == 3 else "goal"})
    lines = stream.getvalue().splitlines()
    assert 10 <= len(lines) <= 11  # a line every tenth of the run, off a terminal
    assert "20/20 trials" in lines[-1] and "/s" in lines[-1]
    assert "left 0 s" in lines[-1] and "failed 1" in lines[-1]
    assert "failed 0" in lines[0] and "left" in lines[0]
