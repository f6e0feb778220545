"""Private helpers: validation and block-wise reading of array-like sources.

Every analysis function accepts, besides numpy arrays, anything that supports
``source[a:b]`` slicing along the first axis and has ``shape`` — in particular
``np.memmap`` and ``h5py.Dataset`` — so that a series longer than memory is read
one block at a time.
"""
from __future__ import annotations

from collections.abc import Iterator
from typing import Any, Union

import numpy as np

ArrayLike = Union[np.ndarray, Any]

#: Default number of float64 values held per block (16 MB of float64; FFT scratch is a few times that).
DEFAULT_BLOCK_VALUES = 2 * 1024 * 1024


def shape_of(source: ArrayLike, name: str) -> tuple[int, ...]:
    """Shape of an array-like, without reading it."""
    shape = getattr(source, "shape", None)
    if shape is None:
        source = np.asarray(source)
        shape = source.shape
    return tuple(int(s) for s in shape)


def is_in_memory(source: ArrayLike) -> bool:
    return isinstance(source, np.ndarray) and not isinstance(source, np.memmap)


def as_float_array(source: ArrayLike, name: str, *, min_ndim: int = 1, max_ndim: int = 3) -> np.ndarray:
    """Read a whole source as a float64 array, checking dimensions and finiteness."""
    arr = np.asarray(source[()] if hasattr(source, "id") else source, dtype=np.float64)
    if not min_ndim <= arr.ndim <= max_ndim:
        raise ValueError(f"{name}: expected {min_ndim} to {max_ndim} dimensions, got shape {arr.shape}")
    if arr.shape[0] == 0:
        raise ValueError(f"{name}: empty along the time axis")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: contains NaN or infinite values")
    return arr


def read_block(source: ArrayLike, start: int, stop: int, name: str) -> np.ndarray:
    """Rows ``start:stop`` of a source as a finite float64 array."""
    block = np.asarray(source[start:stop], dtype=np.float64)
    if not np.all(np.isfinite(block)):
        raise ValueError(f"{name}: contains NaN or infinite values in rows {start}:{stop}")
    return block


def iter_blocks(n: int, block: int) -> Iterator[tuple[int, int]]:
    """Consecutive ``(start, stop)`` pairs covering ``range(n)`` in blocks of ``block`` rows."""
    for start in range(0, n, block):
        yield start, min(start + block, n)


def rows_per_block(shape: tuple[int, ...], block_values: int = DEFAULT_BLOCK_VALUES) -> int:
    """How many rows of a source with this shape fit in ``block_values`` values."""
    per_row = int(np.prod(shape[1:], dtype=np.int64)) if len(shape) > 1 else 1
    return max(1, block_values // max(per_row, 1))


def check_positive(value: float, name: str) -> float:
    value = float(value)
    if not np.isfinite(value) or value <= 0.0:
        raise ValueError(f"{name}: must be a positive finite number, got {value!r}")
    return value


def check_lags(lags: Any, n: int, name: str = "lags") -> np.ndarray:
    """Validate integer lags in ``[0, n-1]``; returned sorted and unique."""
    arr = np.asarray(lags)
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"{name}: expected a non-empty 1-D array of integer lags")
    if not np.issubdtype(arr.dtype, np.integer):
        if not np.all(np.equal(np.mod(arr, 1), 0)):
            raise ValueError(f"{name}: lags are sample counts and must be integers")
        arr = arr.astype(np.int64)
    arr = np.unique(arr.astype(np.int64))
    if arr[0] < 0 or arr[-1] > n - 1:
        raise ValueError(f"{name}: lags must lie in [0, {n - 1}] for a series of {n} samples")
    return arr
