"""Opening a bag, closed or not: `read_bag(path)` → the messages of the topics wanted.

A bag is a folder with metadata.yaml and its storage file(s), or a .mcap / .db3 file. A bag
whose writer never closed (a crash, a power cut) has no metadata.yaml; then its storage file is
read as far as it is complete: an MCAP file without its summary and footer is cut after its
last complete record and given an empty footer (in a temporary copy), a sqlite3 file is copied
with its journal and opened once so that an unfinished transaction is rolled back. Such a bag
is `partial`. A bag that has metadata.yaml must be complete: a truncated file is an error.
"""

from __future__ import annotations

import shutil
import sqlite3
import struct
import tempfile
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from sandbox.bags import BagError, layout, require_rosbags

MCAP_MAGIC = b"\x89MCAP0\r\n"
# a Data End record (crc 0) and a Footer without a summary, then the closing magic
MCAP_TAIL = (
    b"\x0f" + struct.pack("<QI", 4, 0) + b"\x02" + struct.pack("<QQQI", 20, 0, 0, 0) + MCAP_MAGIC
)
NOT_A_BAG = "not a ROS 2 bag (expected metadata.yaml with a .mcap or .db3 file)"


@dataclass
class BagContents:
    """What `read_bag` read: topic types and the messages of the wanted topics, in log order."""

    path: Path
    storage: str  # "mcap" or "sqlite3"
    partial: bool  # the writer never closed: no metadata.yaml
    topics: dict[str, str]  # topic -> message type
    messages: dict[str, list[tuple[int, Any]]] = field(default_factory=dict)  # (log ns, msg)


def _storage_files(bag: Path) -> list[Path]:
    files = sorted(bag.glob("*.mcap")) or sorted(bag.glob("*.db3"))
    if not files:
        raise BagError(f"{bag}: {NOT_A_BAG}")
    return files


def _mcap_readable(src: Path, tmp: Path) -> Path:
    """`src` itself when it is a closed MCAP file, else a copy cut after its last full record."""
    data = src.read_bytes()
    if not data.startswith(MCAP_MAGIC):
        raise BagError(f"{src}: not an MCAP file (expected it to start with the MCAP magic)")
    if len(data) > 45 and data.endswith(MCAP_MAGIC):
        return src
    pos = good = len(MCAP_MAGIC)
    while pos + 9 <= len(data):
        op = data[pos]
        (length,) = struct.unpack_from("<Q", data, pos + 1)
        end = pos + 9 + length
        if end > len(data) or op in (0x02, 0x0F):
            break
        pos = good = end
    if good == len(MCAP_MAGIC):
        raise BagError(f"{src}: the MCAP file holds no complete record (expected a bag)")
    out = tmp / src.name
    out.write_bytes(data[:good] + MCAP_TAIL)
    return out


def _sqlite_readable(src: Path, tmp: Path) -> Path:
    """A copy of `src` (and its journal) with an unfinished transaction rolled back."""
    out = tmp / src.name
    shutil.copyfile(src, out)
    journal = src.with_name(src.name + "-journal")
    if journal.exists():
        shutil.copyfile(journal, tmp / journal.name)
    try:
        with sqlite3.connect(out) as db:  # the first read rolls a hot journal back
            db.execute("SELECT count(*) FROM sqlite_master").fetchone()
        db.close()
    except sqlite3.DatabaseError as exc:
        raise BagError(f"{src}: not a readable sqlite3 bag ({exc})") from None
    return out


def read_bag(path: str | Path, wanted: Mapping[str, str]) -> BagContents:
    """Open the bag at `path` and deserialize the messages of the `wanted` topics (topic →
    type; a topic of another type is listed in `topics` but not read).

    Raises:
        BagError: naming the bag and what is wrong (missing, not a bag, truncated, damaged).
    """
    require_rosbags()
    from rosbags.rosbag2 import Reader
    from rosbags.rosbag2.errors import ReaderError

    p = Path(path)
    if not p.exists():
        raise BagError(f"{p}: no such bag (expected a bag folder or a .mcap/.db3 file)")
    if p.is_file() and p.suffix not in (".mcap", ".db3"):
        raise BagError(f"{p}: {NOT_A_BAG}")
    closed = p.is_dir() and (p / "metadata.yaml").is_file()
    files = [p] if p.is_file() else [] if closed else _storage_files(p)
    storage = "sqlite3" if (files and files[0].suffix == ".db3") else "mcap"
    if closed:
        storage = "sqlite3" if list(p.glob("*.db3")) else "mcap"
    with tempfile.TemporaryDirectory(prefix="bag-") as tmpdir:
        tmp = Path(tmpdir)
        try:
            sources = (
                [p]
                if closed
                else [
                    _sqlite_readable(f, tmp) if f.suffix == ".db3" else _mcap_readable(f, tmp)
                    for f in files
                ]
            )
            out = BagContents(p, storage, not closed and p.is_dir(), {})
            for source in sources:
                _read_one(source, wanted, out, Reader)
        except BagError:
            raise
        except (ReaderError, OSError, ValueError, KeyError, IndexError, struct.error) as exc:
            what = "truncated or damaged" if closed else "damaged"
            raise BagError(f"{p}: the bag is {what} ({type(exc).__name__}: {exc})") from None
    return out


def _read_one(source: Path, wanted: Mapping[str, str], out: BagContents, reader: Any) -> None:
    ts = layout.typestore()
    with reader(source) as r:
        for c in r.connections:
            out.topics.setdefault(c.topic, c.msgtype)
        conns = [c for c in r.connections if wanted.get(c.topic) == c.msgtype]
        if not conns:
            return
        for conn, log_ns, raw in r.messages(connections=conns):
            msg = ts.deserialize_cdr(raw, conn.msgtype)
            out.messages.setdefault(conn.topic, []).append((int(log_ns), msg))
