"""Read a PyTorch zip checkpoint (`model.ckpt`) with the standard library and numpy, no torch.

The file is a zip archive: `PREFIX/data.pkl` (a pickle) and one raw little-endian storage per
tensor in `PREFIX/data/KEY`. The VRNN checkpoint's pickle names four globals only:
`torch._utils._rebuild_tensor_v2`, `torch.FloatStorage`, `collections.OrderedDict` and
`argparse.Namespace`. A restricted unpickler admits exactly these and maps them to harmless
stand-ins: a tensor becomes a float32 `np.ndarray` (copied out of its storage after its
offset, shape and strides are checked to lie inside it), an OrderedDict a dict, a Namespace a
dict of its attributes. A pickle that names any other global (`os.system`, `builtins.eval`,
...) is refused with one line before that global is looked up, so nothing in it runs. The
stand-ins refuse attribute writes, so a pickle cannot patch them either.

`read_checkpoint(path)` returns the whole pickled object so converted; `agents.vrnn.reference.
load_checkpoint` picks the state_dict out of it and checks its keys and shapes.
"""

from __future__ import annotations

import pickle
import zipfile
from collections import OrderedDict
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from agents.config import ConfigError

__all__ = ["CheckpointError", "read_checkpoint"]

MAX_PICKLE_BYTES = 1 << 24  # 16 MiB: the VRNN's pickle is 18 kB
MAX_STORAGE_BYTES = 1 << 28  # 256 MiB over all storages: the VRNN's are 1.2 MB


class CheckpointError(ConfigError):
    """A checkpoint file that cannot be used; the message names the file and the reason."""


class _Sealed(type):
    """Metaclass of the stand-in classes: the pickle's BUILD cannot set class attributes."""

    def __setattr__(cls, name: str, value: Any) -> None:
        raise pickle.UnpicklingError(f"refused: setting {cls.__name__}.{name}")


class _FloatStorage(metaclass=_Sealed):
    """Stand-in for `torch.FloatStorage`: only ever a marker in a persistent id."""

    __slots__ = ()
    dtype = np.dtype("<f4")


class _Namespace(metaclass=_Sealed):
    """Stand-in for `argparse.Namespace`: BUILD fills its `__dict__`; read back as a dict."""


def _rebuild_tensor(storage: Any, offset: Any, size: Any, stride: Any, *rest: Any) -> np.ndarray:
    """`torch._utils._rebuild_tensor_v2(storage, offset, size, stride, requires_grad, hooks)`:
    the tensor as a new contiguous array, after checking it lies inside its storage."""
    if not isinstance(storage, np.ndarray) or storage.ndim != 1:
        raise pickle.UnpicklingError("a tensor whose storage is not a checkpoint storage")
    dims = (offset, *tuple(size), *tuple(stride)) if _is_int_tuple(size, stride) else None
    if dims is None or not isinstance(offset, int) or len(size) != len(stride):
        raise pickle.UnpicklingError("a tensor with a malformed offset, size or stride")
    if any(d < 0 for d in dims) or len(rest) > 3:
        raise pickle.UnpicklingError("a tensor with a negative offset, size or stride")
    if 0 in size:
        return np.zeros(tuple(size), dtype=storage.dtype)
    last = offset + sum((n - 1) * s for n, s in zip(size, stride, strict=True))
    if last >= storage.size:
        raise pickle.UnpicklingError("a tensor that reaches past the end of its storage")
    view = np.lib.stride_tricks.as_strided(
        storage[offset:],
        shape=tuple(size),
        strides=tuple(s * storage.itemsize for s in stride),
        writeable=False,
    )
    return np.array(view, dtype=np.float32)


def _is_int_tuple(*values: Any) -> bool:
    return all(
        isinstance(v, tuple) and all(isinstance(i, int) and not isinstance(i, bool) for i in v)
        for v in values
    )


class _Call(metaclass=_Sealed):
    """A callable the pickle may call (REDUCE) but neither modify nor inspect."""

    __slots__ = ("_fn",)
    _fn: Any

    def __init__(self, fn: Any) -> None:
        object.__setattr__(self, "_fn", fn)

    def __setattr__(self, name: str, value: Any) -> None:
        raise pickle.UnpicklingError(f"refused: setting an attribute {name!r}")

    def __call__(self, *args: Any) -> Any:
        return self._fn(*args)


# what the VRNN checkpoint's pickle names, and what each becomes here
ALLOWED: dict[tuple[str, str], Any] = {
    ("torch._utils", "_rebuild_tensor_v2"): _Call(_rebuild_tensor),
    ("torch", "FloatStorage"): _FloatStorage,
    ("collections", "OrderedDict"): OrderedDict,
    ("argparse", "Namespace"): _Namespace,
}


class _Refused(Exception):
    """A global outside `ALLOWED`: reported as one line, the pickle abandoned."""


class _Unpickler(pickle.Unpickler):
    def __init__(self, data: bytes, archive: zipfile.ZipFile, prefix: str) -> None:
        import io

        super().__init__(io.BytesIO(data))
        self.archive, self.prefix = archive, prefix
        self.storages: dict[str, np.ndarray] = {}
        self.storage_bytes = 0

    def find_class(self, module: str, name: str) -> Any:
        try:
            return ALLOWED[(module, name)]
        except (KeyError, TypeError):
            raise _Refused(f"{module}.{name}") from None

    def persistent_load(self, pid: Any) -> np.ndarray:
        if not (isinstance(pid, tuple) and len(pid) == 5 and pid[0] == "storage"):
            raise pickle.UnpicklingError(f"an unknown persistent id {str(pid)[:60]!r}")
        _, kind, key, _location, numel = pid
        if kind is not _FloatStorage or not isinstance(key, str) or not key.isdigit():
            raise pickle.UnpicklingError(f"a storage that is not a float32 storage ({key!r})")
        if key not in self.storages:
            info = self.archive.getinfo(f"{self.prefix}data/{key}")
            if not isinstance(numel, int) or info.file_size != 4 * numel:
                raise pickle.UnpicklingError(f"storage {key}: its size does not match")
            self.storage_bytes += info.file_size
            if self.storage_bytes > MAX_STORAGE_BYTES:
                raise pickle.UnpicklingError("the storages are larger than a checkpoint's")
            raw = self.archive.read(info)
            self.storages[key] = np.frombuffer(raw, dtype=_FloatStorage.dtype)
        return self.storages[key]


def _plain(obj: Any, depth: int = 0) -> Any:
    """The unpickled object with the stand-ins replaced by dicts and lists."""
    if depth > 50:
        raise pickle.UnpicklingError("nesting deeper than a checkpoint's")
    if isinstance(obj, _Namespace):
        obj = dict(vars(obj))
    if isinstance(obj, dict):
        return {k: _plain(v, depth + 1) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return type(obj)(_plain(v, depth + 1) for v in obj)
    if obj is None or isinstance(obj, bool | int | float | str | np.ndarray):
        return obj
    raise pickle.UnpicklingError(f"an object of type {type(obj).__name__}")


def _fail(path: Path, why: str) -> NoReturn:
    raise CheckpointError(f"{path}: {why}")


def _prefix(path: Path, archive: zipfile.ZipFile) -> tuple[str, bytes]:
    """The archive's folder (`archive/` in the VRNN's) and its pickle."""
    pickles = [n for n in archive.namelist() if n.endswith("data.pkl") and n.count("/") <= 1]
    if len(pickles) != 1:
        _fail(path, "expected a PyTorch checkpoint archive with one data.pkl")
    info = archive.getinfo(pickles[0])
    if info.file_size > MAX_PICKLE_BYTES:
        _fail(path, "its data.pkl is larger than a checkpoint's")
    byteorder = pickles[0].removesuffix("data.pkl") + "byteorder"
    if byteorder in archive.namelist() and archive.read(byteorder).strip() != b"little":
        _fail(path, "expected a little-endian PyTorch checkpoint")
    return pickles[0].removesuffix("data.pkl"), archive.read(info)


def read_checkpoint(path: str | Path) -> Any:
    """The object pickled in the PyTorch zip checkpoint at `path`, tensors as float32 arrays.

    Raises:
        CheckpointError: the file is missing or unreadable, is not a PyTorch zip checkpoint,
            or its pickle names a global other than the four a VRNN checkpoint holds (refused
            before anything in it runs).
    """
    p = Path(path)
    try:
        with zipfile.ZipFile(p) as archive:
            prefix, data = _prefix(p, archive)
            try:
                obj = _Unpickler(data, archive, prefix).load()
            except _Refused as exc:
                _fail(
                    p,
                    f"refused: its pickle names {exc}, which a VRNN checkpoint does not "
                    "hold (only tensors, float32 storages, OrderedDict and argparse."
                    "Namespace); nothing in it was run",
                )
            return _plain(obj)
    except CheckpointError:
        raise
    except FileNotFoundError:
        _fail(p, "no such file")
    except IsADirectoryError:
        _fail(p, "expected the checkpoint file, not a folder")
    except zipfile.BadZipFile:
        _fail(p, "expected a PyTorch zip checkpoint (model.ckpt), not a zip archive")
    except OSError as exc:
        _fail(p, f"cannot read the checkpoint ({exc.strerror or exc})")
    except (
        pickle.UnpicklingError,
        EOFError,
        ValueError,
        TypeError,
        KeyError,
        IndexError,
        AttributeError,
        OverflowError,
        RecursionError,
        MemoryError,
    ) as exc:
        _fail(p, f"expected a PyTorch checkpoint; its pickle cannot be read ({exc})"[:300])
