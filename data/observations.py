"""An observation as the study store keeps it: bytes, dtype and shape, raw or zlib-compressed (``ObservationBlob``).

``encode_observation`` packs the state a ``StepRecord`` holds (RAM, state vector
or pixels), ``decode_observation`` gives the array back. A blob's dtype and shape
bound what it may hold (``MAX_OBSERVATION_BYTES``), so a damaged or hostile blob
is refused before it is expanded.
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass

import numpy as np

from data.checks import check_choice, fail
from data.errors import RecordError

OBSERVATION_CODECS = ("raw", "zlib")
COMPRESS_ABOVE_BYTES = 4096
MAX_OBSERVATION_BYTES = 64 * 2**20
"""The largest observation a blob may hold (64 MiB; a stack of four 84x84 frames is 28 KiB, an RGB
Atari screen 100 KiB): a stored shape beyond it is refused before anything is decompressed."""


@dataclass(frozen=True, slots=True)
class ObservationBlob:
    """An observation as stored: its bytes (raw or zlib-compressed), dtype string and shape."""

    data: bytes
    dtype: str
    """numpy dtype string with byte order, e.g. ``'|u1'``, ``'<f4'``."""
    shape: tuple[int, ...]
    codec: str = "raw"

    def __post_init__(self) -> None:
        check_choice("ObservationBlob", "codec", self.codec, OBSERVATION_CODECS)
        if not isinstance(self.data, bytes):
            raise fail("ObservationBlob", "data", "bytes", type(self.data).__name__)


def encode_observation(
    observation: np.ndarray | None, codec: str = "auto", *, compress_above: int = COMPRESS_ABOVE_BYTES
) -> ObservationBlob | None:
    """Pack an observation for a ``StepRecord``; ``codec`` "auto" compresses arrays of ``compress_above`` bytes or more.

    ``None`` stays None (a session may store no observations, e.g. large pixels).
    """
    if observation is None:
        return None
    array = np.ascontiguousarray(observation)
    if array.dtype.hasobject:
        raise RecordError(f"observation: expected a numeric array, got dtype {array.dtype}")
    if array.nbytes > MAX_OBSERVATION_BYTES:
        raise RecordError(f"observation: expected at most {MAX_OBSERVATION_BYTES} bytes, got {array.nbytes}")
    raw = array.tobytes()
    if codec == "auto":
        codec = "zlib" if len(raw) >= compress_above else "raw"
    check_choice("observation", "codec", codec, (*OBSERVATION_CODECS, "auto"))
    data = zlib.compress(raw, 1) if codec == "zlib" else raw
    return ObservationBlob(data=data, dtype=array.dtype.str, shape=tuple(int(n) for n in array.shape), codec=codec)


def observation_nbytes(dtype: str, shape: tuple[int, ...]) -> int:
    """The bytes an array of ``dtype`` and ``shape`` holds, checked: a numeric dtype, sizes >= 0, at most the cap."""
    try:
        kind = np.dtype(dtype)
    except TypeError as error:
        raise RecordError(f"observation blob: expected a numpy dtype string such as '<f4', got {dtype!r}") from error
    if kind.hasobject or kind.itemsize == 0:
        raise RecordError(f"observation blob: expected a numeric dtype, got {dtype!r}")
    if not isinstance(shape, tuple) or any(isinstance(n, bool) or not isinstance(n, int) or n < 0 for n in shape):
        raise RecordError(f"observation blob: expected a shape of sizes >= 0, got {shape!r}")
    nbytes = math.prod(shape) * kind.itemsize
    if nbytes > MAX_OBSERVATION_BYTES:
        raise RecordError(
            f"observation blob: expected at most {MAX_OBSERVATION_BYTES} bytes, got a shape {shape} of {dtype!r} "
            f"that needs {nbytes}"
        )
    return nbytes


def _inflate(data: bytes, expected: int, dtype: str, shape: tuple[int, ...]) -> bytes:
    """zlib ``data`` decompressed to exactly ``expected`` bytes; at most ``expected`` + 1 are ever produced."""
    what = f"{expected} bytes for shape {shape} of {dtype!r}"
    inflater = zlib.decompressobj()
    try:
        raw = inflater.decompress(data, expected + 1)  # a max_length of 0 would mean no limit: never pass 0
    except zlib.error as error:
        raise RecordError(
            f"observation blob: expected zlib data of {what}, got data zlib cannot read ({error})"
        ) from error
    if len(raw) > expected:
        raise RecordError(
            f"observation blob: expected zlib data of {what}, got data that decompresses to more "
            "(refused without decompressing the rest)"
        )
    if not inflater.eof:
        raise RecordError(f"observation blob: expected zlib data of {what}, got a stream that ends early")
    if len(raw) != expected:
        raise RecordError(f"observation blob: expected zlib data of {what}, got {len(raw)} bytes")
    if inflater.unused_data:
        raise RecordError(f"observation blob: expected one zlib stream, got {len(inflater.unused_data)} bytes after it")
    return raw


def decode_observation(blob: ObservationBlob) -> np.ndarray:
    """The array a blob holds (a fresh, writable array).

    The blob's dtype and shape say how many bytes it may hold (at most ``MAX_OBSERVATION_BYTES``):
    compressed data is decompressed only that far, so a zip bomb is refused, not expanded.
    """
    expected = observation_nbytes(blob.dtype, tuple(blob.shape))
    if blob.codec == "zlib":
        raw = _inflate(blob.data, expected, blob.dtype, tuple(blob.shape))
    elif len(blob.data) != expected:
        raise RecordError(
            f"observation blob: expected {expected} raw bytes for shape {tuple(blob.shape)} of {blob.dtype!r}, "
            f"got {len(blob.data)}"
        )
    else:
        raw = blob.data
    return np.frombuffer(raw, dtype=np.dtype(blob.dtype)).reshape(blob.shape).copy()
