"""Validation at the door: one helper that coerces inputs and names what is wrong.

Every public function of gnet passes its array arguments through :func:`as_array`
(node indices through :func:`as_indices`, scalars through :func:`as_positive` /
:func:`as_int`) once, on entry. The errors
are ``ValueError`` (or ``TypeError`` for a value of the wrong kind altogether) whose
message names the argument, what it got and what it expected, so that a user never
sees a traceback from deep inside numpy or scipy.
"""

from __future__ import annotations

import numbers

import numpy as np


def _describe(shape) -> str:
    dims = ", ".join("N" if s is None else str(s) for s in shape)
    return "(" + dims + ("," if len(shape) == 1 else "") + ")"


def as_array(
    name: str,
    value,
    *,
    shape: tuple | None = None,
    dtype=np.float64,
    finite: bool = True,
    positive: bool = False,
    nonnegative: bool = False,
    copy: bool = True,
) -> np.ndarray:
    """Return ``value`` as a read-only numpy array of ``dtype``, checked.

    Parameters
    ----------
    name : str
        The argument's name, used in error messages.
    shape : tuple of int or None, optional
        Expected shape; ``None`` entries match any length.
    dtype : numpy dtype
        ``np.float64`` (the default), an integer dtype (values must be integral) or bool.
    finite, positive, nonnegative : bool
        Reject NaN/inf; require > 0; require >= 0.
    """
    if value is None:
        raise ValueError(f"{name}: got None, expected an array of shape {_describe(shape or ())}")
    dt = np.dtype(dtype)
    if (isinstance(value, np.ndarray) and not value.flags.writeable and value.dtype == dt
            and (shape is None or (value.ndim == len(shape) and all(
                s is None or s == r for s, r in zip(shape, value.shape))))):
        copy = False  # a read-only array of the right kind (e.g. a network's) is shared
    try:
        raw = np.asarray(value)
    except Exception as exc:  # ragged lists and the like
        raise ValueError(f"{name}: could not be read as an array ({exc})") from None
    if raw.dtype == object or raw.dtype.kind in "USV":
        raise ValueError(f"{name}: expected numbers, got an array of dtype {raw.dtype}")
    if shape is not None:
        ok = raw.ndim == len(shape) and all(s is None or s == r for s, r in zip(shape, raw.shape))
        if not ok:
            raise ValueError(f"{name}: expected shape {_describe(shape)}, got {raw.shape}")
    if dt.kind in "iu":
        if raw.dtype.kind == "f":
            if not np.all(np.isfinite(raw)):
                raise ValueError(f"{name}: contains NaN or infinite values, expected integers")
            if np.any(raw != np.round(raw)):
                raise ValueError(f"{name}: contains non-integer values, expected integers")
        elif raw.dtype.kind not in "iub":
            raise ValueError(f"{name}: expected integers, got dtype {raw.dtype}")
        arr = raw.astype(dt, copy=copy)
    elif dt.kind == "b":
        if raw.dtype.kind != "b":
            raise ValueError(f"{name}: expected a boolean array, got dtype {raw.dtype}")
        arr = raw.astype(bool, copy=copy)
    else:
        if raw.dtype.kind == "c":
            raise ValueError(f"{name}: expected real numbers, got complex values")
        arr = raw.astype(dt, copy=copy)
        if finite and not np.all(np.isfinite(arr)):
            bad = np.flatnonzero(~np.isfinite(arr.ravel()))
            raise ValueError(
                f"{name}: {bad.size} NaN or infinite value(s), first at flat index {bad[0]}"
            )
    if positive and arr.size and not np.all(arr > 0):
        bad = np.flatnonzero(~(arr.ravel() > 0))
        raise ValueError(
            f"{name}: {bad.size} value(s) are not positive (first "
            f"{arr.ravel()[bad[0]].item()!r} at flat index {bad[0]}); expected values > 0"
        )
    if nonnegative and arr.size and not np.all(arr >= 0):
        bad = np.flatnonzero(~(arr.ravel() >= 0))
        raise ValueError(
            f"{name}: {bad.size} negative value(s) (first {arr.ravel()[bad[0]].item()!r} at flat "
            f"index {bad[0]}); expected values >= 0"
        )
    arr.flags.writeable = False
    return arr


def as_int(name: str, value, *, minimum: int | None = None) -> int:
    """Return ``value`` as a Python int, rejecting bools, floats with a fraction and
    values below ``minimum``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        if isinstance(value, numbers.Real) and float(value).is_integer():
            value = int(value)
        else:
            raise ValueError(f"{name}: expected an integer, got {value!r}")
    value = int(value)
    if minimum is not None and value < minimum:
        raise ValueError(f"{name}: expected an integer >= {minimum}, got {value}")
    return value


def as_preset(value, presets: dict, kind: type):
    """The preset ``value`` names (a key of ``presets``) or ``value`` itself if it is a
    ``kind``; names starting with ``_`` (test presets) work but are not listed."""
    if isinstance(value, str):
        if value not in presets:
            listed = sorted(k for k in presets if not k.startswith("_"))
            raise ValueError(f"preset: unknown preset {value!r}; choose one of {listed}")
        value = presets[value]
    if not isinstance(value, kind):
        raise ValueError(f"preset: expected a preset name or a {kind.__name__}, got {value!r}")
    return value


def as_indices(name: str, value, n: int, *, item: str = "entry") -> np.ndarray:
    """Return ``value`` as a read-only (K,) int64 array of node indices in 0..n−1.

    Stricter than ``as_array(..., dtype=np.int64)``: booleans (``True`` is not node 1),
    numbers with a fraction (2.7 is not node 2), non-numbers, negative indices (−1 is
    not "the last node": nothing wraps around) and indices >= ``n`` are all refused
    with a ``ValueError`` that names the offending ``item`` (e.g. "edge 2" or "entry
    1"), the value and the valid range. Integral floats such as 2.0 are accepted.
    """
    if isinstance(value, np.ndarray):
        if value.dtype.kind == "b":
            raise ValueError(f"{name}: got booleans, expected node indices 0..{n - 1} "
                             "(True is not node 1); pass integer indices, e.g. "
                             "np.flatnonzero(mask)")
    elif isinstance(value, (list, tuple)):
        for k, v in enumerate(value):
            if isinstance(v, (bool, np.bool_)) or not isinstance(v, numbers.Real) or not (
                    isinstance(v, numbers.Integral) or float(v).is_integer()):
                raise ValueError(f"{name}: {item} {k} is {v!r}, not a node index; expected "
                                 f"integers 0..{n - 1} (no booleans, no fractions)")
    arr = as_array(name, value, shape=(None,), dtype=np.int64)
    bad = np.flatnonzero((arr < 0) | (arr >= n))
    if bad.size:
        k = int(bad[0])
        v = int(arr[k])
        why = ("node indices count from 0 and never wrap around" if v < 0
               else f"there are only {n} nodes")
        raise ValueError(f"{name}: {item} {k} names node {v}, but {why} (valid indices "
                         f"0..{n - 1}; {bad.size} index(es) out of range)")
    return arr


def as_positive(name: str, value) -> float:
    """Return ``value`` as a finite float > 0."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name}: expected a positive number, got {value!r}")
    v = float(value)
    if not np.isfinite(v) or v <= 0:
        raise ValueError(f"{name}: expected a finite number > 0, got {value!r}")
    return v


def as_rng(seed) -> np.random.Generator:
    """A ``numpy.random.Generator`` from ``seed`` (None, a non-negative int, a
    ``SeedSequence`` or a ``Generator``). Never touches global random state."""
    if isinstance(seed, np.random.Generator):
        return seed
    if isinstance(seed, np.random.SeedSequence):
        return np.random.default_rng(seed)
    if seed is None:
        return np.random.default_rng()
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise ValueError(
            "seed: expected None, a non-negative integer, a SeedSequence or a Generator, "
            f"got {seed!r}"
        )
    return np.random.default_rng(int(seed))


def as_frame(name: str, df, columns=(), *, hint: str = ""):
    """Return ``df`` if it is a non-empty pandas DataFrame holding ``columns``; else a
    ``ValueError`` naming the argument (``hint`` says where such a table comes from)."""
    import pandas as pd

    if not isinstance(df, pd.DataFrame):
        raise ValueError(f"{name}: expected a DataFrame{hint}, got {type(df).__name__}")
    missing = [c for c in columns if c not in df.columns]
    if missing:
        raise ValueError(f"{name}: missing column(s) {missing}; it has {list(df.columns)}{hint}")
    if df.empty:
        raise ValueError(f"{name}: the table has no rows{hint}")
    return df
