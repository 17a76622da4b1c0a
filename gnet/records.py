"""Records: results saved as data only, with a checksum and the key they were made for.

A *record* is what a resume cache holds (a finished realization, the tables of a part of
``gnet paper``): a tree of

* dicts (keys ``str`` or ``int``), lists and tuples;
* numpy arrays and numpy scalars of numeric, bool, datetime or fixed-width string dtype
  (no object arrays);
* pandas DataFrames with numpy numeric, bool or datetime columns, or ``object`` or pandas
  extension (``str``, ``Int64``, ...) columns whose values are JSON scalars; the row index
  is a default RangeIndex or one such column;
  ``attrs`` a tree of this list;
* JSON scalars: None, bool, int, float (NaN and ±inf included, as Python's json writes
  them), str.

:func:`write_record` stores one record as a single ``.npz`` file (written atomically): every
array as an ``.npy`` member, and a member ``__manifest__`` holding, as UTF-8 JSON, the
format and its version, the tree's structure (scalars and string columns inline), the
``key`` the record was made for (a JSON-serializable dict: parameters, seeds, code
versions) and the sha256 of the payload (structure, key and every array's name, dtype,
shape and bytes). :func:`read_record` opens the file with ``numpy.load`` refusing
object arrays (the one place gnet reads a cache): nothing in it can run code; it recomputes
the checksum, compares the key and rebuilds the tree, or raises :class:`RecordError` saying
which file failed and why. :func:`read_checked` is the resume form: a missing file is
"not there", a file that fails is logged as a warning and also "not there", so that the
caller computes it again.

Values come back with their types and dtypes (an ``np.float64`` stays one, a DataFrame
column keeps its dtype), so results computed from a loaded record are bit for bit those
computed from the original.
"""

from __future__ import annotations

import hashlib
import io
import json
import logging
import numbers
from pathlib import Path

import numpy as np
import pandas as pd

from gnet._files import atomic_path, json_default, sigint_held

log = logging.getLogger(__name__)

#: The ``format`` field of a record's manifest.
FORMAT = "gnet-record"
#: Version of the record layout (the manifest and the structure encoding).
VERSION = 1
#: Name of the manifest member inside the ``.npz`` file.
MANIFEST = "__manifest__"
#: Suffix of record files.
SUFFIX = ".npz"


class RecordError(ValueError):
    """A record file cannot be used: unreadable, not a gnet record, damaged (checksum),
    or made for another key. ``.path`` names the file."""

    def __init__(self, path, message: str):
        self.path = str(path)
        super().__init__(f"{self.path}: {message}")


# ---------------------------------------------------------------------- encoding
_COLUMN_KINDS = "biufcmMSU"  # numpy dtype kinds stored as arrays (no objects)


def _json_scalar(value):
    """``value`` as a JSON scalar (numpy scalars as Python ones), or raise TypeError."""
    if value is None or isinstance(value, bool | str):
        return value
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, numbers.Integral):
        return int(value)
    if isinstance(value, numbers.Real):
        return float(value)
    raise TypeError(f"{type(value).__name__} value {value!r}")


class _Encoder:
    """Turns a tree into (structure, arrays): arrays are named a0, a1, ... in order."""

    def __init__(self):
        self.arrays: dict[str, np.ndarray] = {}

    def array(self, a: np.ndarray, where: str) -> str:
        if a.dtype.hasobject:
            raise ValueError(f"record: {where} is an array of Python objects ({a.dtype}); "
                             "a record holds numeric, bool, datetime or string arrays only")
        name = f"a{len(self.arrays)}"
        self.arrays[name] = a
        return name

    def column(self, s: pd.Series, where: str) -> dict:
        dtype = s.dtype
        if isinstance(dtype, np.dtype) and dtype.kind in _COLUMN_KINDS:
            return {"array": self.array(s.to_numpy(), where)}
        if isinstance(dtype, np.dtype) and dtype.kind == "O":
            missing = np.zeros(len(s), bool)  # objects are kept as they are (None, NaN)
        else:  # pandas extension dtypes (str, Int64, boolean, ...): missing values as None
            missing = np.asarray(s.isna())
            try:
                same = pd.api.types.pandas_dtype(str(dtype)) == dtype
            except TypeError:
                same = False
            if not same:
                raise ValueError(f"record: {where} has dtype {dtype}, which its name does not "
                                 "restore; convert it to a numpy or str dtype before saving")
        try:
            values = [None if m else _json_scalar(v) for v, m in zip(s.tolist(), missing)]
        except TypeError as exc:
            raise ValueError(f"record: {where} holds a {exc}; a record's columns hold "
                             "numbers, booleans, dates or strings") from None
        return {"values": values, "dtype": str(dtype)}

    def frame(self, df: pd.DataFrame, where: str) -> dict:
        if isinstance(df.columns, pd.MultiIndex) or isinstance(df.index, pd.MultiIndex):
            raise ValueError(f"record: {where} has a MultiIndex; reset it before saving")
        try:
            labels = [_json_scalar(c) for c in df.columns]
            name = _json_scalar(df.columns.name)
        except TypeError as exc:
            raise ValueError(f"record: {where} has a column label {exc}") from None
        cols = [self.column(df.iloc[:, k], f"{where} column {labels[k]!r}")
                for k in range(df.shape[1])]
        index = df.index
        plain = isinstance(index, pd.RangeIndex) and index.start == 0 and index.step == 1
        node = {"$": "frame", "rows": len(df), "labels": labels, "label_name": name,
                "columns": cols, "attrs": self.tree(dict(df.attrs), f"{where}.attrs")}
        if not plain:
            node["index"] = self.column(index.to_series(), f"{where} index")
            node["index_name"] = _json_scalar(index.name) if index.name is not None else None
        return node

    def tree(self, value, where: str = "record"):
        if isinstance(value, pd.DataFrame):
            return self.frame(value, where)
        if isinstance(value, np.ndarray):
            return {"$": "array", "name": self.array(value, where)}
        if isinstance(value, np.generic):
            return {"$": "scalar", "name": self.array(np.asarray(value), where)}
        if value is None or isinstance(value, bool | int | float | str):
            return value
        if isinstance(value, list):
            return [self.tree(v, f"{where}[{k}]") for k, v in enumerate(value)]
        if isinstance(value, tuple):
            return {"$": "tuple", "items": [self.tree(v, f"{where}[{k}]")
                                            for k, v in enumerate(value)]}
        if isinstance(value, dict):
            for k in value:
                if isinstance(k, bool) or not isinstance(k, str | int):
                    raise ValueError(f"record: {where} has the key {k!r}; a record's dict keys "
                                     "are strings or integers")
            return {"$": "dict", "items": [[k, self.tree(v, f"{where}[{k!r}]")]
                                           for k, v in value.items()]}
        raise ValueError(f"record: {where} is a {type(value).__name__}; a record holds dicts, "
                         "lists, tuples, numpy arrays and scalars, DataFrames and JSON scalars")


def _decode_column(node: dict, arrays: dict, rows: int):
    if "array" in node:
        values = arrays[node["array"]]
    else:
        values = pd.array(node["values"], dtype=node["dtype"]) if node["dtype"] != "object" \
            else np.array(node["values"] + [None], dtype=object)[:-1]
    if len(values) != rows:
        raise ValueError(f"a column has {len(values)} values for {rows} rows")
    return values


def _decode(node, arrays: dict):
    if isinstance(node, list):
        return [_decode(v, arrays) for v in node]
    if not isinstance(node, dict):
        return node
    kind = node["$"]
    if kind == "array":
        return arrays[node["name"]]
    if kind == "scalar":
        return arrays[node["name"]][()]
    if kind == "tuple":
        return tuple(_decode(v, arrays) for v in node["items"])
    if kind == "dict":
        return {k: _decode(v, arrays) for k, v in node["items"]}
    if kind == "frame":
        rows = node["rows"]
        data = {k: _decode_column(c, arrays, rows) for k, c in enumerate(node["columns"])}
        index = None
        if "index" in node:
            index = pd.Index(_decode_column(node["index"], arrays, rows),
                             name=node["index_name"])
        df = pd.DataFrame(data, index=index if index is not None else pd.RangeIndex(rows))
        df.columns = pd.Index(node["labels"], name=node["label_name"])
        df.attrs = _decode(node["attrs"], arrays)
        return df
    raise ValueError(f"unknown node kind {kind!r}")


def _normal_key(key) -> dict:
    if not isinstance(key, dict):
        raise ValueError(f"key: expected a dict (parameters, seeds, code versions), "
                         f"got {type(key).__name__}")
    try:
        return json.loads(json.dumps(key, sort_keys=True, default=json_default))
    except (TypeError, ValueError) as exc:
        raise ValueError(f"key: must be JSON-serializable ({exc})") from None


def _checksum(structure, key: dict, arrays: dict) -> str:
    h = hashlib.sha256()
    h.update(json.dumps({"structure": structure, "key": key}, sort_keys=True).encode())
    for name, a in arrays.items():
        a = np.ascontiguousarray(a)
        h.update(f"\n{name} {a.dtype.str} {a.shape}\n".encode())
        h.update(a.tobytes())
    return h.hexdigest()


# ---------------------------------------------------------------------- files
def write_record(path, value, key: dict) -> Path:
    """Write ``value`` (a record tree, see the module docstring) to ``path`` atomically.

    Parameters
    ----------
    path : path-like
        The ``.npz`` file to write (its folder is created).
    value : record tree
    key : dict
        What the record was made for (JSON-serializable); :func:`read_record` refuses the
        record for any other key.

    Returns
    -------
    Path
        ``path``. A value that is not a record tree raises ValueError naming the part.
    """
    from gnet import __version__

    key = _normal_key(key)
    enc = _Encoder()
    structure = enc.tree(value)
    manifest = {"format": FORMAT, "version": VERSION, "gnet": __version__, "key": key,
                "structure": structure, "sha256": _checksum(structure, key, enc.arrays)}
    blob = np.frombuffer(json.dumps(manifest, sort_keys=True).encode(), dtype=np.uint8)
    # built in memory, then written: a Ctrl-C that lands while np.savez opens or closes its
    # zip file leaves the zip to its finalizer, which wrote to our file, closed by then
    # ("Exception ignored in ZipFile.__del__ ... seek of closed file" after gnet's line)
    buffer = io.BytesIO()
    np.savez(buffer, **enc.arrays, **{MANIFEST: blob})
    # and written with a Ctrl-C held back (milliseconds): one landing between the with
    # statement and atomic_path's own handling left .NAME.xxxxxxxx.tmp behind (seen with
    # --workers 2 under load); it is raised once the record is in place
    with sigint_held(), atomic_path(path) as tmp, open(tmp, "wb") as fh:
        fh.write(buffer.getbuffer())
    return Path(path)


def read_record(path, key: dict):
    """Read, verify and return the record at ``path`` made for ``key``.

    Raises
    ------
    FileNotFoundError
        No file at ``path``.
    RecordError
        The file is not a gnet record (e.g. a serialized Python object: it is never
        deserialized), is truncated or
        damaged (zip CRC or the manifest's sha256 does not match), or was made for another
        key (e.g. another realization's record copied over this one).
    """
    path = Path(path)
    want = _normal_key(key)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such record")
    try:
        with np.load(path, allow_pickle=False) as z:
            if not isinstance(z, np.lib.npyio.NpzFile) or MANIFEST not in z.files:
                raise RecordError(path, "not a gnet record (no manifest)")
            manifest = json.loads(bytes(z[MANIFEST]).decode())
            arrays = {n: z[n] for n in z.files if n != MANIFEST}
    except RecordError:
        raise
    except AttributeError:  # np.load returned a plain array (an .npy file)
        raise RecordError(path, "not a gnet record (a bare .npy array)") from None
    except Exception as exc:  # noqa: BLE001 - whatever the bytes are, they are not used
        raise RecordError(path, f"not a readable gnet record ({type(exc).__name__}: {exc})") \
            from None
    if not isinstance(manifest, dict) or manifest.get("format") != FORMAT:
        raise RecordError(path, "not a gnet record (wrong manifest format)")
    if manifest.get("version") != VERSION:
        raise RecordError(path, f"record layout version {manifest.get('version')!r}, this gnet "
                                f"reads {VERSION}")
    try:
        structure, stored_key = manifest["structure"], manifest["key"]
        arrays = {n: arrays[n] for n in sorted(arrays, key=lambda n: int(n[1:]))}
        ok = _checksum(structure, stored_key, arrays) == manifest["sha256"]
    except (KeyError, ValueError, TypeError) as exc:
        raise RecordError(path, f"damaged manifest ({exc})") from None
    if not ok:
        raise RecordError(path, "checksum mismatch: the content changed after it was written")
    if stored_key != want:
        diff = sorted(k for k in set(want) | set(stored_key) if want.get(k) != stored_key.get(k))
        raise RecordError(path, f"made for another key (differs in {diff})")
    try:
        return _decode(structure, arrays)
    except (KeyError, ValueError, TypeError, IndexError) as exc:
        raise RecordError(path, f"damaged structure ({exc})") from None


def read_checked(path, key: dict, *, what: str = "gnet") -> tuple[bool, object]:
    """``(True, value)`` for a valid record at ``path`` made for ``key``; ``(False, None)``
    when there is no file or when it fails :func:`read_record` (then a warning of the
    logger ``gnet.records`` names the file and what failed, prefixed by ``what``, and the
    caller computes the record again)."""
    try:
        return True, read_record(path, key)
    except FileNotFoundError:
        return False, None
    except RecordError as exc:
        log.warning("%s: %s; not used, computing it again", what, exc)
        return False, None
