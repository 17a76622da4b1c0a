"""What every ``gnet study`` shares: the run's settings (:class:`StudyRun`), one writer per
output folder with the count of saved pieces on an interruption (:func:`one_writer`), the
``study.json`` check that refuses a folder of another study, preset or seed
(:func:`check_study`), and JSON values of a row (:func:`json_value`).

The studies themselves (:func:`gnet.study.npi`, :func:`gnet.study.topology.topology`) build
on these, so that their resume, lock and record guarantees are one piece of code.
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np

from gnet._files import one_writer, read_run_json, write_text

__all__ = ["StudyRun", "check_study", "json_value", "one_writer"]


@dataclasses.dataclass(frozen=True, kw_only=True)
class StudyRun:
    """The settings of one study run that its steps share: the output folder ``out``
    (created), the preset, the root ``seed``, the local ``workers`` and the ``progress``
    bars."""

    out: Path
    preset: object
    seed: int
    workers: int
    progress: bool

    @property
    def ident(self) -> dict:
        """What the records of a preset and seed are keyed by (without the code
        versions, which each study adds)."""
        return {"preset": self.preset.to_dict(), "seed": self.seed}


def check_study(out: Path, info: dict) -> None:
    """Write ``out/study.json`` (``info``: the study's name under ``"study"``, its
    ``preset`` and ``seed``), after refusing a folder that holds another study, preset or
    seed (a ValueError naming what it holds and the fix). A ``study.json`` without a
    ``"study"`` key is one of ``gnet study npi`` (written before there were others)."""
    path = out / "study.json"
    old = read_run_json(path)
    if old is not None:
        held = (old.get("study", "npi"), old.get("preset"), old.get("seed"))
        if held != (info.get("study", "npi"), info["preset"], info["seed"]):
            preset = old.get("preset")
            name = preset.get("name") if isinstance(preset, dict) else preset
            raise ValueError(f"out: {str(out)!r} holds a study {held[0]!r} of the preset "
                             f"{name!r} with seed {old.get('seed')!r}; use another --out "
                             "folder for this study, preset and seed")
    write_text(path, json.dumps(info, indent=2))


def json_value(x):
    """``x`` as a JSON value of a record's row: NaN and infinities become None, numpy
    scalars Python ones."""
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, np.generic):
        return json_value(x.item())
    return x
