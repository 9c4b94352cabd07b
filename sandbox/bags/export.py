"""Run directories → bags: `export_run` for one, `export_all` for every run under a folder.

The bag goes to `OUT/NAME` (NAME: the run directory's name; with `export_all`, its path under
the folder). Everything is written into a temporary folder beside the destination and renamed
into place at the end, so a failure leaves nothing behind; an existing destination is an
error before anything is written.
"""

from __future__ import annotations

from pathlib import Path

from agents.recording import RecordingError, read_meta, read_tick_rows
from sandbox.bags import BagError, layout, require_rosbags, staged
from sandbox.bags.writer import BagWriter


def run_directories(folder: str | Path) -> list[Path]:
    """Every run directory (meta.json + ticks.jsonl) at or under `folder`, sorted."""
    root = Path(folder)
    if (root / "meta.json").is_file() and (root / "ticks.jsonl").is_file():
        return [root]
    return sorted(p.parent for p in root.rglob("ticks.jsonl") if (p.parent / "meta.json").is_file())


def write_bag(run_dir: str | Path, bag: str | Path, storage: str = "mcap") -> int:
    """Write the bag of one run directory at `bag` (a new folder); returns the message count."""
    meta = read_meta(run_dir)
    rows = read_tick_rows(run_dir)
    if not rows:
        raise RecordingError(f"{Path(run_dir) / 'ticks.jsonl'}: expected at least one tick")
    writer = BagWriter(bag, meta, storage)
    writer.open()
    try:
        for row in rows:
            writer.write_row(row)
    except BaseException:
        writer.abort()
        raise
    writer.close()
    return writer.messages


def export_runs(
    folder: str | Path, out: str | Path, storage: str = "mcap", *, every: bool = False
) -> list[Path]:
    """Export the run at `folder` (or, with `every`, each run under it) into `out`.

    Returns:
        the bag folders written.
    Raises:
        BagError: `folder` holds no run, or a destination exists; RecordingError: a bad run.
    """
    require_rosbags()
    if storage not in layout.STORAGES:
        raise BagError(f"--storage {storage}: expected one of {', '.join(layout.STORAGES)}")
    src = Path(folder)
    if every:
        runs = run_directories(src)
        if not runs:
            raise BagError(f"{src}: expected a study or pilot folder holding run directories")
        names = [r.relative_to(src) if r != src else Path(r.name) for r in runs]
    else:
        read_meta(src)  # names the problem when it is not a run directory
        runs, names = [src], [Path(src.name)]
    dest = Path(out)
    for name in names:
        if (dest / name).exists():
            raise BagError(f"--out {dest}: {dest / name} exists already; expected a new bag")
    with staged(dest, ".export-") as tmp:
        for run, name in zip(runs, names, strict=True):
            (tmp / name).parent.mkdir(parents=True, exist_ok=True)
            write_bag(run, tmp / name, storage)
        done = []
        for name in names:
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            (tmp / name).rename(dest / name)
            done.append(dest / name)
        return done
