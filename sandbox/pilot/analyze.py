"""Analysis of a pilot study: `recordings/STUDY/*/session.json` and the trials they name.

Objective metrics come from each trial's recording through the simulated study's code
(`batch.analyse` → `metrics.trial_metrics`, `report.summarise`, `report.table_md`,
`report.tests_md`, the figures of `plots`), so a pilot and a simulated study are measured and
tested the same way. Subjective measures: per participant and condition the mean of each
subscale's items (reverse items reversed, `questionnaires.subscale_scores`), Cronbach's alpha
per subscale over every complete response, then Friedman, Kendall's W, paired Wilcoxon with
Holm correction and Cohen's d (`stats.compare`).

Which trials count: the final attempt of every main-phase trial step, `done` (the world ended
it) or `aborted` (the experimenter ended it: a failed trial). Practice trials, `repeated` and
`interrupted` attempts are not analysed but counted and listed with their reasons, as are
missing recordings, incomplete questionnaires and unfinished sessions.
"""

from __future__ import annotations

import math
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

from agents.recording import RecordingError
from sandbox.analysis import report, stats
from sandbox.analysis.writer import study_figures, write_outputs
from sandbox.pilot import questionnaires as qn
from sandbox.pilot.session import FINAL
from sandbox.pilot.session_schema import read_session_file

SUBSCALE_LABELS = {
    "warmth": "Warmth",
    "competence": "Competence",
    "discomfort": "Discomfort",
    "fluency": "Fluency",
}


def load_sessions(root: str | Path) -> list[tuple[Path, dict[str, Any]]]:
    """Every `PARTICIPANT/session.json` under `root`, sorted by participant ID."""
    root = Path(root)
    if not root.is_dir():
        raise RecordingError(f"{root}: expected a study folder (recordings/STUDY)")
    out = []
    for path in sorted(root.glob("*/session.json")):
        out.append((path.parent, read_session_file(path)))
    if not out:
        raise RecordingError(f"{root}: expected PARTICIPANT/session.json files; found none")
    return sorted(out, key=lambda s: s[1]["participant"])


def conditions_of(sessions: list[tuple[Path, dict[str, Any]]]) -> dict[str, str]:
    """Condition id → label, in the order of the first session's study file."""
    out: dict[str, str] = {}
    for _, data in sessions:
        for cid, c in data["conditions"].items():
            out.setdefault(cid, c["label"])
    return out


def final_attempts(data: dict[str, Any]) -> list[dict[str, Any]]:
    """The last final (`done`/`aborted`) attempt of every main-phase trial step."""
    last: dict[int, dict[str, Any]] = {}
    for t in data["trials"]:
        if t["phase"] == "main" and t["status"] in FINAL:
            last[t["step"]] = t
    return [last[k] for k in sorted(last)]


def trial_rows(sessions: list[tuple[Path, dict[str, Any]]], labels: dict[str, str]) -> tuple:
    """Rows in the simulated study's format (participant index, `robot` = condition label),
    and the attempts whose recording is missing or unreadable."""
    from sandbox.simstudy.batch import analyse

    rows, missing = [], []
    for k, (folder, data) in enumerate(sessions):
        for t in final_attempts(data):
            where = {
                "participant_id": data["participant"],
                "step": t["step"],
                "condition": t["condition"],
                "start": t["start"],
            }
            run_dir = folder / t["run_dir"] if t.get("run_dir") else None
            try:
                if run_dir is None:
                    raise RecordingError("no run directory recorded")
                row = analyse(str(run_dir), series=True)
            except (RecordingError, OSError) as exc:
                missing.append({**where, "run_dir": str(run_dir), "error": str(exc)})
                continue
            rows.append(
                {
                    "key": f"{data['participant']}/{t['run_dir']}",
                    "participant": k,
                    "robot": labels[t["condition"]],
                    "status": t["status"],
                    "reason": t["reason"],
                    "block": t["block"],
                    "trial": t["trial"],
                    "recording": str(run_dir),
                    **where,
                    **row,
                }
            )
    return rows, missing


def subjective(sessions: list[tuple[Path, dict[str, Any]]], labels: dict[str, str]) -> dict:
    """Subscale scores per participant and condition, alpha per subscale, and the tests."""
    cids, names = list(labels), list(labels.values())
    scores = {s: np.full((len(sessions), len(cids)), math.nan) for s in qn.SUBSCALES}
    responses: list[dict[str, int]] = []
    incomplete = []
    for k, (_, data) in enumerate(sessions):
        for q in data["questionnaires"]:
            answers = {i: a["value"] for i, a in q["answers"].items()}
            if answers:
                responses.append(answers)
            missing = [i for i in q["order"] if i not in answers]
            if missing:
                who = {"participant_id": data["participant"], "condition": q["condition"]}
                incomplete.append({**who, "missing_items": missing})
            for sub, v in qn.subscale_scores(answers).items():
                if v is not None:
                    scores[sub][k, cids.index(q["condition"])] = v
    out: dict[str, Any] = {}
    for sub, m in scores.items():
        items = qn.item_matrix(responses, sub)
        out[SUBSCALE_LABELS.get(sub, sub)] = {
            "questionnaire": qn.SUBSCALE_OF[sub],
            "alpha": qn.cronbach_alpha(items),
            "alpha_n": int(items.shape[0]),
            "per_condition": {n: stats.describe(m[:, j]) for j, n in enumerate(names)},
            "tests": {**stats.compare(m, names), "n_complete": int(len(stats.complete_rows(m)))},
            "scores": m.tolist(),
        }
    return {"subscales": out, "incomplete": incomplete}


def quality(sessions: list[tuple[Path, dict[str, Any]]], missing: list) -> dict[str, Any]:
    """What was not analysed and why: sessions, repeats, aborts, interruptions, recordings."""
    people: list[dict[str, Any]] = []
    listed: dict[str, list[dict[str, Any]]] = {"repeated": [], "aborted": [], "interrupted": []}
    for _, data in sessions:
        trials = data["trials"]
        planned = [s for s in data["plan"] if s["kind"] == "trial" and s["phase"] == "main"]
        done = {t["step"] for t in final_attempts(data)}
        counts = Counter(t["status"] for t in trials)
        people.append(
            {
                "participant_id": data["participant"],
                "status": data["status"],
                "order": data["order"],
                "auto": data.get("auto", False),
                "main_trials": f"{len(done)}/{len(planned)}",
                "practice_trials": sum(
                    t["phase"] == "practice" and t["status"] in FINAL for t in trials
                ),
                **{s: counts.get(s, 0) for s in ("repeated", "aborted", "interrupted")},
                "questionnaires_complete": sum(
                    q["completed"] is not None for q in data["questionnaires"]
                ),
            }
        )
        for t in trials:
            if t["status"] in listed:
                listed[t["status"]].append(
                    {
                        "participant_id": data["participant"],
                        "phase": t["phase"],
                        "condition": t["condition"],
                        "step": t["step"],
                        "attempt": t["attempt"],
                        "start": t["start"],
                        "reason": t["reason"],
                        "run_dir": t["run_dir"],
                    }
                )
    studies = sorted({d.get("study_sha256", "") for _, d in sessions})
    return {"sessions": people, **listed, "missing_recordings": missing, "study_versions": studies}


def analyze(root: str | Path, out: str | Path | None = None) -> dict[str, Any]:
    """Analyse the pilot in `root`; write summary.json, report.md and the figures into `out`
    (default: `root`). Returns the summary."""
    root = Path(root)
    out = Path(out) if out is not None else root
    sessions = load_sessions(root)  # a folder that holds no study is refused before any write
    out.mkdir(parents=True, exist_ok=True)
    labels = conditions_of(sessions)
    names = list(labels.values())
    rows, missing = trial_rows(sessions, labels)
    summary = report.summarise(rows, names, len(sessions))
    figures = study_figures(rows, {n: n for n in names}, out)
    first = sessions[0][1]
    summary = {
        "study": {
            "name": first["study"],
            "folder": str(root),
            "conditions": labels,
            "participants": [d["participant"] for _, d in sessions],
        },
        **summary,
        "subjective": subjective(sessions, labels),
        "quality": quality(sessions, missing),
        "figures": figures,
        "trials": [{k: v for k, v in r.items() if k != "series"} for r in rows],
    }
    return write_outputs(out, summary, report_lines)


def _fmt(d: dict[str, Any] | None) -> str:
    if not d or not d.get("n") or d.get("mean") is None:
        return "–"
    return f"{d['mean']:.2f}" + ("" if d.get("sd") is None else f" ({d['sd']:.2f})")


def _table(header: list[str], rows: list[list[Any]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|---" * len(header) + "|"]
    return lines + ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]


def subjective_md(sub: dict[str, Any], names: list[str]) -> list[str]:
    """Subscale means (sd) per condition with alpha, then the tests, as markdown lines."""
    rows = []
    for label, s in sub["subscales"].items():
        alpha = stats.alpha_text(s["alpha"], int(s["alpha_n"]))
        rows.append([label] + [_fmt(s["per_condition"][n]) for n in names] + [alpha])
    lines = _table(["Scale"] + names + ["Cronbach's α"], rows)
    lines += [
        "",
        "Mean (sd) over participants of each participant's subscale mean (RoSAS 1–9, Fluency "
        "1–7, reverse items scored 8 − x); α over every complete response.",
        "",
    ]
    tests = {label: s["tests"] for label, s in sub["subscales"].items()}
    table = report.tests_md({"tests": tests})
    return lines + table[: table.index("")]


def _quality_md(q: dict[str, Any], sub: dict[str, Any]) -> list[str]:
    keys = [
        "participant_id",
        "status",
        "order",
        "main_trials",
        "practice_trials",
        "repeated",
        "aborted",
        "interrupted",
        "questionnaires_complete",
    ]
    rows = [[" → ".join(p[k]) if k == "order" else p[k] for k in keys] for p in q["sessions"]]
    header = [
        "Participant",
        "Status",
        "Order",
        "Main trials",
        "Practice trials",
        "Repeated",
        "Aborted",
        "Interrupted",
        "Questionnaires complete",
    ]
    lines = ["## Sessions", "", *_table(header, rows), ""]
    if len(q["study_versions"]) > 1:
        lines += [
            f"**The sessions used {len(q['study_versions'])} different versions of the "
            "study file** (see each participant's study.toml).",
            "",
        ]
    for kind, what in (
        ("aborted", "Aborted trials (analysed as failed trials)"),
        ("repeated", "Repeated attempts (not analysed)"),
        ("interrupted", "Interrupted attempts (not analysed)"),
    ):
        items = q[kind]
        lines.append(f"**{what}: {len(items)}**" + (":" if items else ""))
        lines += [
            f"- {t['participant_id']} step {t['step']} attempt {t['attempt']} "
            f"({t['phase']}, {t['condition'] or 'practice'}, {t['start']}): "
            f"{t['reason'] or 'no reason given'}"
            for t in items
        ]
        lines.append("")
    miss = q["missing_recordings"]
    lines.append(f"**Missing or unreadable recordings: {len(miss)}**" + (":" if miss else ""))
    lines += [f"- {m['participant_id']} step {m['step']}: {m['error']}" for m in miss]
    inc = sub["incomplete"]
    lines += ["", f"**Incomplete questionnaires: {len(inc)}**" + (":" if inc else "")]
    lines += [
        f"- {i['participant_id']} {i['condition']}: {len(i['missing_items'])} items "
        f"unanswered ({', '.join(i['missing_items'])})"
        for i in inc
    ]
    return lines


def report_lines(summary: dict[str, Any]) -> list[str]:
    """report.md of a pilot, from its summary."""
    s, names = summary["study"], list(summary["study"]["conditions"].values())
    n = len(s["participants"])
    lines = [
        f"# Pilot study `{s['name']}`: {', '.join(names)}",
        "",
        f"{n} participant(s): {', '.join(s['participants'])}; from `{s['folder']}`. "
        "Final attempts of the main trials only; see Sessions for everything else.",
        "",
        "## Objective metrics",
        "",
        *report.table_md(summary),
        "",
        "## Tests (objective)",
        "",
        *report.tests_md(summary),
        "",
        "## Subjective measures",
        "",
        *subjective_md(summary["subjective"], names),
        "",
        *_quality_md(summary["quality"], summary["subjective"]),
        "",
        "## Figures",
        "",
    ]
    return lines + [f"![{k}]({v})" for k, v in summary["figures"].items()]
