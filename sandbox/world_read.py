"""The state of a World's bodies in one call into Chipmunk (pymunk's batch API).

Reading a body through pymunk's properties costs about a microsecond each, and even Chipmunk's
own getters cost 0.1-0.3 us a call from Python; `World._read` needs thirteen numbers of three
bodies every tick. `BodyReader` asks Chipmunk once for the angle, position, velocity and
angular velocity of every body of the space (`pymunk.batch`), into a buffer it keeps, and picks
the wanted numbers out of it with one `itemgetter`: the same doubles the getters return.

The space must not gain or lose bodies after the reader is made (a World never does): the
buffer is sized, and each body's place in it found, once.
"""

from __future__ import annotations

from collections.abc import Sequence
from operator import itemgetter

import pymunk
from pymunk._chipmunk_cffi import ffi, lib
from pymunk.batch import BodyFields, get_body_layout

__all__ = ["FIELDS", "BodyReader"]

FIELDS = {  # what can be read of a body, and its place in the body's record
    "angle": (BodyFields.ANGLE, 0),
    "x": (BodyFields.POSITION, 0),
    "y": (BodyFields.POSITION, 1),
    "vx": (BodyFields.VELOCITY, 0),
    "vy": (BodyFields.VELOCITY, 1),
    "omega": (BodyFields.ANGULAR_VELOCITY, 0),
}
_ALL = BodyFields.ANGLE | BodyFields.POSITION | BodyFields.VELOCITY | BodyFields.ANGULAR_VELOCITY
_each_body = lib.cpSpaceEachBody
_get_batched = ffi.addressof(lib, "pmSpaceBodyGetIteratorFuncBatched")


class BodyReader:
    """Reads chosen fields of chosen bodies of `space` in one call.

    Args:
        space: the space (its bodies fixed from now on).
        wanted: (body, field names) pairs; the fields are keys of `FIELDS` (angle rad, x y m,
            vx vy m/s, omega rad/s).
    """

    def __init__(
        self, space: pymunk.Space, wanted: Sequence[tuple[pymunk.Body, Sequence[str]]]
    ) -> None:
        self._space = space._space
        # pymunk.batch.Buffer never frees its arrays: these are freed with the reader
        self._ints = ffi.gc(lib.pmIntArrayNew(0), lib.pmIntArrayFree)
        self._array = ffi.gc(lib.pmFloatArrayNew(0), lib.pmFloatArrayFree)
        self._data = ffi.new("pmBatchedData *")
        self._data.floatArray, self._data.intArray = self._array, self._ints
        self._data.fields = BodyFields.BODY_ID.value
        _each_body(self._space, _get_batched, self._data)
        order = [self._ints.arr[k] for k in range(self._ints.num)]  # body ids
        self._data.fields = _ALL.value
        _each_body(self._space, _get_batched, self._data)  # sizes the array, once
        self._view = memoryview(ffi.buffer(self._array.arr, 8 * self._array.num)).cast("d")
        layout = get_body_layout(_ALL)
        stride = layout.float_stride
        picks = []
        for body, names in wanted:
            start = order.index(body.id) * stride
            for name in names:
                flag, component = FIELDS[name]
                picks.append(start + layout[flag][0] + component)
        self._pick = itemgetter(*picks)

    def read(self) -> tuple[float, ...]:
        """The wanted fields, in the order asked for, as plain floats."""
        self._array.num = 0  # refill from the start; the array keeps its size
        _each_body(self._space, _get_batched, self._data)
        return self._pick(self._view)  # type: ignore[no-any-return]
