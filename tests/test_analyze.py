"""Pilot analysis: scales and tests against scipy on fixed data; a whole pilot, gaps reported."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import stats as sps

from sandbox.cli import main
from sandbox.pilot import questionnaires as qn
from sandbox.pilot.analyze import subjective
from sandbox.pilot.run import run_auto, run_to_end, start_trial, stop_trial
from sandbox.pilot.session import Session
from sandbox.pilot.study_file import parse_study
from tests.short_study import short_study

LABELS = {"a": "A", "b": "B", "c": "C"}


def fixed_sessions() -> tuple[list, np.ndarray]:
    """Six participants x three conditions; answers from a fixed generator, with structure."""
    rng = np.random.default_rng(20250101)
    ids = list(qn.ITEMS)
    raw = np.zeros((6, 3, len(ids)), dtype=int)
    sessions = []
    for p in range(6):
        qs = []
        for c, cid in enumerate(LABELS):
            for j, iid in enumerate(ids):
                q = qn.questionnaire_of(iid)
                level = q.low + (q.high - q.low) * (0.3 + 0.2 * c + 0.05 * p)
                v = int(np.clip(round(level + rng.normal(0, 1.0)), q.low, q.high))
                raw[p, c, j] = v
            answers = {iid: {"value": int(raw[p, c, j]), "t": "x"} for j, iid in enumerate(ids)}
            qs.append({"condition": cid, "order": ids, "answers": answers, "completed": "x"})
        sessions.append((Path("."), {"participant": f"P{p}", "questionnaires": qs}))
    return sessions, raw


def test_subscales_alpha_and_tests_match_hand_and_scipy_values() -> None:
    sessions, raw = fixed_sessions()
    result = subjective(sessions, LABELS)["subscales"]
    ids = list(qn.ITEMS)
    for sub, label in (("warmth", "Warmth"), ("fluency", "Fluency")):
        cols = [ids.index(i) for i in qn.SUBSCALES[sub]]
        rev = np.array([qn.ITEMS[i].reverse for i in qn.SUBSCALES[sub]])
        items = raw[:, :, cols].astype(float)
        items = np.where(rev, 8 - items, items)  # reverse items: 8 - x (Fluency, 1..7)
        means = items.mean(axis=2)  # (participants, conditions)
        r = result[label]
        np.testing.assert_allclose(np.array(r["scores"]), means)
        flat = items.reshape(-1, len(cols))
        k = flat.shape[1]
        alpha = k / (k - 1) * (1 - flat.var(axis=0, ddof=1).sum() / flat.sum(1).var(ddof=1))
        assert r["alpha"] == pytest.approx(alpha, abs=1e-12) and r["alpha_n"] == 18
        fr = r["tests"]["friedman"]
        ref = sps.friedmanchisquare(*means.T)
        assert fr["chi2"] == pytest.approx(ref.statistic) and fr["p"] == pytest.approx(ref.pvalue)
        assert fr["kendall_w"] == pytest.approx(ref.statistic / (6 * 2))
        pairs = r["tests"]["pairwise"]
        raw_p = [sps.wilcoxon(means[:, i], means[:, j]).pvalue for i, j in ((0, 1), (0, 2), (1, 2))]
        order = np.argsort(raw_p)
        holm = np.empty(3)
        running = 0.0
        for rank, idx in enumerate(order):
            running = max(running, min(1.0, (3 - rank) * raw_p[idx]))
            holm[idx] = running
        for pr, p, ph, (i, j) in zip(pairs, raw_p, holm, ((0, 1), (0, 2), (1, 2)), strict=True):
            assert (pr["a"], pr["b"]) == (list(LABELS.values())[i], list(LABELS.values())[j])
            assert pr["p"] == pytest.approx(p) and pr["p_holm"] == pytest.approx(ph)
            d = means[:, i] - means[:, j]
            pooled = math.sqrt((means[:, i].var(ddof=1) + means[:, j].var(ddof=1)) / 2)
            assert pr["d"] == pytest.approx(d.mean() / pooled)
        per = r["per_condition"]["B"]
        assert per["mean"] == pytest.approx(means[:, 1].mean())
        assert per["sd"] == pytest.approx(means[:, 1].std(ddof=1))


def partial_session(root: Path, study) -> None:  # type: ignore[no-untyped-def]
    """P03: a repeated attempt, an aborted trial, then a questionnaire left half done."""
    s = Session.create(root, study, "P03", auto=True)
    step = s.next_step()
    runner, att = start_trial(s, step, human_spec="committed:left")
    for _ in range(30):
        runner.step()
    stop_trial(s, runner, att, "repeated", "participant let go of or dropped the stick")
    run_to_end(s, *start_trial(s, step, human_spec="committed:left"))
    step = s.next_step()
    runner, att = start_trial(s, step, human_spec="committed:left")
    for _ in range(20):
        runner.step()
    stop_trial(s, runner, att, "aborted", "experimenter stopped the robot for safety")
    run_to_end(s, *start_trial(s, s.next_step(), human_spec="committed:right"))
    q_step = s.next_step()
    q = s.questionnaire(q_step)
    for item in q["order"][:10]:
        s.answer(q_step, item, 5)
    s.finish("stopped")


def test_a_pilot_is_analysed_and_its_gaps_are_reported(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    study = parse_study(short_study(1.5, 0), "studies/short.toml", "short")
    root = tmp_path / "short"
    for p in ("P01", "P02"):
        run_auto(Session.create(tmp_path, study, p, auto=True), say=lambda _: None)
    partial_session(tmp_path, study)
    assert main(["analyze", str(root)]) == 0
    out = capsys.readouterr().out
    assert "3 participant(s), 15 trials analysed; 1 aborted, 1 repeated" in out
    summary = json.loads((root / "summary.json").read_text())
    conds = summary["conditions"]
    assert list(conds) == ["IC-MPC", "Vanilla-MPC"]
    assert sum(c["trials"] for c in conds.values()) == 15
    assert conds["Vanilla-MPC"]["outcomes"].get("aborted") == 1  # P03: permutation 3 mod 2
    assert conds["Vanilla-MPC"]["trials"] == 9 and conds["IC-MPC"]["trials"] == 6
    assert summary["tests"]["success"]["n_complete"] == 2  # P03 never met IC-MPC
    sub = summary["subjective"]
    assert sub["subscales"]["Warmth"]["tests"]["n_complete"] == 2
    assert sub["incomplete"][0]["participant_id"] == "P03"
    assert len(sub["incomplete"][0]["missing_items"]) == 15
    q = summary["quality"]
    assert [p["status"] for p in q["sessions"]] == ["complete", "complete", "stopped"]
    assert q["sessions"][2]["main_trials"] == "3/6"
    assert q["repeated"][0]["reason"] == "participant let go of or dropped the stick"
    report = (root / "report.md").read_text()
    for text in (
        "## Subjective measures",
        "Cronbach's α",
        "Aborted trials (analysed as failed trials): 1",
        "Repeated attempts (not analysed): 1",
        "Incomplete questionnaires: 1",
        "P03 step 1 attempt 1",
        "Kendall's W",
        "p (Holm)",
        "no pass: ",  # trials that ended before the stick passed the box, named
        "| – (n = 2: too few) |",  # two participants: no test is printed
    ):
        assert text in report, text
    assert "None: " not in report and "p = 1.000" not in report
    assert (root / "trajectories.png").stat().st_size > 5000
    assert (root / "entropy.png").stat().st_size > 5000


def test_analyze_refuses_a_folder_without_sessions(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["analyze", str(tmp_path)]) == 2
    assert "session.json files; found none" in capsys.readouterr().err


def test_a_pilot_stopped_before_its_second_condition_is_still_analysed(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # one participant, stopped after one trial: the other condition has no trial at all
    study = parse_study(short_study(1.5, 0), "studies/short.toml", "short")
    s = Session.create(tmp_path, study, "P01", auto=True)
    step = s.next_step()
    while step is not None and step.phase != "main":  # skip the practice
        run_to_end(s, *start_trial(s, step, human_spec="committed:left"))
        step = s.next_step()
    assert step is not None
    run_to_end(s, *start_trial(s, step, human_spec="committed:left"))
    s.finish("stopped")
    assert main(["analyze", str(tmp_path / "short")]) == 0
    conds = json.loads((tmp_path / "short" / "summary.json").read_text())["conditions"]
    empty = [name for name, c in conds.items() if c["trials"] == 0]
    assert len(empty) == 1
    assert "| – (0/0) |" in (tmp_path / "short" / "report.md").read_text()
    assert (tmp_path / "short" / "trajectories.png").stat().st_size > 5000


def test_statistics_of_too_small_samples_are_not_printed() -> None:
    from sandbox.analysis import stats
    from sandbox.analysis.report import pair_cells, pair_text

    assert stats.alpha_text(-14.4, 2) == "– (n = 2: too few)"
    assert stats.alpha_text(-0.3, 5) == "– (n = 5: too few)"  # negative from few answers
    assert stats.alpha_text(-0.3, 12) == "-0.30 (n = 12)"  # a real disagreement of the items
    assert stats.alpha_text(0.84, 24) == "0.84 (n = 24)"
    pair = {"a": "A", "b": "B", "n": 1, "w": 0.0, "p": 1.0, "p_holm": 1.0, "d": 0.5, "d_z": 0.5}
    assert pair_text(pair) == "Wilcoxon – (n = 1: too few)"
    assert pair_cells(pair) == "– (n = 1: too few) | – | – | – | – | 1"
    big = {**pair, "n": 8, "w": 3.0, "p": 0.039, "p_holm": 0.039}
    assert pair_text(big) == "Wilcoxon W = 3.0, p = 0.039, n = 8"
    assert pair_cells(big) == "3.0 | 0.039 | 0.039 | 0.50 | 0.50 | 8"
    # the threshold: below 6 pairs the exact test cannot reach p < 0.05 at all
    a, b = np.arange(5.0), np.arange(5.0) + 1.0
    assert stats.wilcoxon(a, b)[1] > 0.05
    assert stats.wilcoxon(np.arange(6.0), np.arange(6.0) + 1.0)[1] < 0.05
