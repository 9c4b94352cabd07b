"""`main.py check RUN_DIR`: re-simulate a recording and report whether it reproduces exactly."""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import tempfile
from pathlib import Path

HELP = "re-simulate a recording with its person replayed; exit 0 if it reproduces tick by tick"
EPILOG = (
    "exit codes: 0 reproduced, 1 differs (the first tick and field are printed), 2 bad input, "
    "3 nothing to re-simulate (a real robot's recording, an imported bag: the line says why)"
)
NOT_RESIMULABLE = 3


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Add the check arguments."""
    p.epilog = EPILOG
    p.add_argument("run_dir", metavar="RUN_DIR", help="a run directory (meta.json + ticks.jsonl)")
    p.add_argument("--keep", metavar="DIR", help="keep the re-simulated run under DIR")
    p.add_argument("--json", action="store_true", help="print one JSON object")


def run(args: argparse.Namespace) -> int:
    """Re-simulate and compare; 0 when identical, 1 with the first differing tick and field."""
    from agents.recording_reader import read_meta
    from sandbox.reproduce import compare_runs, resimulate, why_not

    run_dir = Path(args.run_dir)
    meta = read_meta(run_dir)
    reason = why_not(meta)
    if reason is not None:
        if args.json:
            print(json.dumps({"run_dir": str(run_dir), "reproduced": None, "why_not": reason}))
        else:
            print(f"not re-simulated: {reason} ({run_dir})")
        return NOT_RESIMULABLE
    keep: str | None = args.keep
    out_dir = keep or tempfile.mkdtemp(prefix="check_")
    try:
        new = resimulate(run_dir, out_dir)
        columns = meta.get("columns")
        columns = columns.get("obs") if isinstance(columns, dict) else None
        n, mismatch = compare_runs(run_dir, new, columns)
    finally:
        if not keep:
            shutil.rmtree(out_dir, ignore_errors=True)
    if args.json:
        out = {
            "run_dir": str(run_dir),
            "reproduced": mismatch is None,
            "ticks": n,
            "resimulated": str(new) if args.keep else None,
        }
        if mismatch is not None:
            out.update(
                tick=mismatch.tick,
                t=mismatch.t,
                field=mismatch.field,
                recorded=mismatch.recorded,
                resimulated_value=mismatch.resimulated,
            )
        print(json.dumps(out))
    elif mismatch is None:
        print(f"reproduced: {n} ticks identical at the recorder's precision ({run_dir})")
    else:
        print(f"NOT reproduced after {n} identical ticks: {mismatch}", file=sys.stdout)
    return 0 if mismatch is None else 1
