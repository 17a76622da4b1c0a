"""A disc packing at rest: :class:`Packing`, its ForceNetwork and its folder format.

The folder format is gnet's packing format (shared with :mod:`gnet.io`):

* ``particles.csv``: ``id`` (0..N−1 in order), ``x``, ``y``, ``radius`` (y down, units
  a_D), and ``theta``, ``vx``, ``vy``, ``omega``.
* ``contacts.csv``: ``i``, ``j``, ``fn`` (normal force, compressive positive),
  ``overlap`` (|δr| >= 0), ``dx``, ``dy`` (branch vector from i to j, minimum image; for
  a wall, from the disc centre vertically to the wall surface), ``stiffness``
  (d𝓕/d|δr|). Walls appear only in ``j``: −1 bottom wall, −2 top wall. Each contact once.
* ``meta.json``: ``format`` "gnet-packing", ``version`` 1, ``box_x``, ``box_y`` (wall
  separation), ``walls`` {``top``, ``bottom``} (surface y), ``wall_velocity``,
  ``pressure`` Π, ``pressure_ratio`` Π/Π₀, ``reference_pressure`` Π₀, ``law``,
  ``units``, ``criterion`` (what the stage required and which part was met),
  ``residuals``, ``params``, ``seed``, ``stage``, ``time``, ``steps``, and ``checksums``:
  the sha256 of ``particles.csv`` and ``contacts.csv`` as written.

Floats are written with 17 significant digits, so a packing read back restores the
simulation state bit for bit (this is how stages are checkpointed). ``meta.json`` is
written last: a folder without it is an unfinished write. :meth:`Packing.read` checks the
files against the ``checksums`` of ``meta.json`` (when present), so a table edited or
damaged after writing is an error, not a packing.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from pathlib import Path

import numpy as np
import pandas as pd

from gnet._files import json_default, write_text
from gnet._validate import as_array
from gnet.io import FileFormatError
from gnet.io.gnet_csv import FILE_KEYS, PARTICLE_EXTRAS, read_gnet_tables, write_gnet_tables
from gnet.io.gnet_csv import FORMAT as FORMAT
from gnet.io.gnet_csv import VERSION as VERSION
from gnet.md.system import State
from gnet.network import BOTTOM_WALL_ID, TOP_WALL_ID, ForceNetwork, packing_network

#: The tables whose sha256 :meth:`Packing.write` records in ``meta.json["checksums"]``.
CHECKED_FILES = ("particles.csv", "contacts.csv")


def _sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


UNITS = {"length": "a_D (mean disc radius)", "mass": "m_D (disc mass)",
         "stiffness": "K (disc spring constant)", "time": "sqrt(m_D/K)",
         "force": "K a_D", "pressure": "K (force per length)"}
_CONTACTS = ("i", "j", "fn", "overlap")


@dataclasses.dataclass(frozen=True, eq=False)
class Packing:
    """A packing of N discs between two walls, periodic in x: a :class:`State` at rest
    with its contact forces.

    Attributes
    ----------
    state : State
        The discs and walls (positions, velocities, θ, ω, radii, wall positions and
        velocities, the periodic width, time and steps; y down, reduced units). ``pos``,
        ``vel``, ``theta``, ``omega``, ``radius``, ``wall_y``, ``wall_v`` and ``box_x``
        read through to it.
    contacts : DataFrame
        Columns i, j (walls −2 top, −1 bottom), fn, overlap, dx, dy, stiffness.
    pressure : float
        Π = F_wall / L.
    meta : dict
        Everything else of ``meta.json`` (law, criterion, residuals, params, ...). Its
        ``time`` and ``steps``, when present, must equal the state's.
    """

    state: State
    contacts: pd.DataFrame
    pressure: float
    meta: dict = dataclasses.field(default_factory=dict)

    def __post_init__(self):
        st = self.state
        if not isinstance(st, State):
            raise TypeError(f"state: expected a gnet.md.system.State, got {type(st).__name__}")
        for key in ("time", "steps"):
            if key in self.meta and self.meta[key] != getattr(st, key):
                raise ValueError(f"meta[{key!r}] = {self.meta[key]!r} disagrees with the "
                                 f"state's {key} {getattr(st, key)!r}")
        s = object.__setattr__
        c = self.contacts
        missing = [k for k in _CONTACTS if k not in c.columns]
        if missing:
            raise ValueError(f"contacts: missing column(s) {missing}; has {list(c.columns)}")
        n = st.n
        i = as_array("contacts.i", c["i"].to_numpy(), shape=(None,), dtype=np.int64)
        j = as_array("contacts.j", c["j"].to_numpy(), shape=(None,), dtype=np.int64)
        if i.size and (i.min() < 0 or i.max() >= n):
            raise ValueError(f"contacts.i: must name discs 0..{n - 1}")
        ok = ((j >= 0) & (j < n)) | (j == BOTTOM_WALL_ID) | (j == TOP_WALL_ID)
        if not ok.all():
            raise ValueError(f"contacts.j: must name discs 0..{n - 1} or walls "
                             f"{BOTTOM_WALL_ID} (bottom) / {TOP_WALL_ID} (top)")
        as_array("contacts.fn", c["fn"].to_numpy(), shape=(None,))
        as_array("contacts.overlap", c["overlap"].to_numpy(), shape=(None,), nonnegative=True)
        p = float(self.pressure)
        if not np.isfinite(p) or p < 0:
            raise ValueError(f"pressure: expected a finite number >= 0, got {self.pressure!r}")
        s(self, "pressure", p)
        s(self, "contacts", c.reset_index(drop=True))
        s(self, "meta", dict(self.meta))

    # ---------------------------------------------------------------- views
    pos = property(lambda self: self.state.pos, doc="(N, 2) disc centres (y down).")
    vel = property(lambda self: self.state.vel, doc="(N, 2) disc velocities.")
    theta = property(lambda self: self.state.theta, doc="(N,) disc angles θ.")
    omega = property(lambda self: self.state.omega, doc="(N,) angular velocities ω.")
    radius = property(lambda self: self.state.radius, doc="(N,) disc radii a_i.")
    wall_y = property(lambda self: self.state.wall_y, doc="(top, bottom) wall surfaces.")
    wall_v = property(lambda self: self.state.wall_v, doc="(top, bottom) wall velocities.")
    box_x = property(lambda self: self.state.box_x, doc="The periodic width L.")

    @property
    def n(self) -> int:
        return int(self.pos.shape[0])

    @property
    def n_contacts(self) -> int:
        """N_C: disc–disc contacts."""
        return int((self.contacts["j"] >= 0).sum())

    @property
    def n_wall_contacts(self) -> int:
        return int((self.contacts["j"] < 0).sum())

    @property
    def Z(self) -> float:
        """Mean number of contacts per disc, (2 N_C + wall contacts) / N (rattlers
        included)."""
        return (2 * self.n_contacts + self.n_wall_contacts) / self.n

    @property
    def delta_R(self) -> float:
        """δR of the paper's Eq. "md_deviation": the mean of |δr|/(a_i + a_j) over the
        disc–disc contacts (a wall has infinite radius). NaN without contacts."""
        c = self.contacts[self.contacts["j"] >= 0]
        if len(c) == 0:
            return float("nan")
        i, j = c["i"].to_numpy(), c["j"].to_numpy()
        return float(np.mean(c["overlap"].to_numpy() / (self.radius[i] + self.radius[j])))

    def summary(self) -> dict:
        """One row of ``stages.csv``: pressure, ratio, MD steps, time, FIRE steps of the
        quench, δR, N_C, Z, criterion met, residuals (``normal_residual``: the largest
        normal-force imbalance of a disc relative to 𝓕̄)."""
        res = self.meta.get("residuals", {})
        crit = self.meta.get("criterion", {})
        return {"stage": self.meta.get("stage"), "pressure": self.pressure,
                "pressure_ratio": self.meta.get("pressure_ratio"),
                "steps": self.meta.get("stage_steps"), "time": self.meta.get("stage_time"),
                "quench_steps": crit.get("quench_steps"),
                "delta_R": self.delta_R, "contacts": self.n_contacts,
                "wall_contacts": self.n_wall_contacts, "Z": self.Z,
                "met": crit.get("met"), "quench": crit.get("quench"),
                **{k: res.get(k) for k in ("v_equiv", "force_residual", "wall_residual",
                                           "normal_residual")}}

    def normal_balance(self) -> pd.DataFrame:
        """Force balance of each disc under its normal contact forces alone, from
        ``contacts`` (𝓕 along the branch vector, pushing i away from j).

        Returns one row per disc: ``id``, ``contacts`` (with 𝓕 > 0, walls included),
        ``sum_fn`` (Σ𝓕), ``fx``, ``fy`` (Σ𝓕 n̂, units K a_D, y down) and ``residual``
        = |(fx, fy)|. ``attrs["walls"]`` holds {"top", "bottom"}: |Σ𝓕 on the wall −
        F_wall| / F_wall (F_wall = Π L). At mechanical rest (no friction, paper Sec.
        III.B) every residual vanishes.
        """
        c = self.contacts
        i, j = c["i"].to_numpy(), c["j"].to_numpy()
        fn = c["fn"].to_numpy(float)
        d = c[["dx", "dy"]].to_numpy(float)
        n_hat = -d / np.hypot(d[:, 0], d[:, 1])[:, None]  # from j to i
        disc = j >= 0
        n = self.n
        fx = np.bincount(i, fn * n_hat[:, 0], n) - np.bincount(j[disc], (fn * n_hat[:, 0])[disc], n)
        fy = np.bincount(i, fn * n_hat[:, 1], n) - np.bincount(j[disc], (fn * n_hat[:, 1])[disc], n)
        loaded = fn > 0
        count = np.bincount(i[loaded], minlength=n) + np.bincount(j[disc & loaded], minlength=n)
        total = np.bincount(i, fn, n) + np.bincount(j[disc], fn[disc], n)
        out = pd.DataFrame({"id": np.arange(n), "contacts": count, "sum_fn": total, "fx": fx,
                            "fy": fy, "residual": np.hypot(fx, fy)})
        f_wall = self.pressure * self.box_x
        out.attrs["walls"] = {
            name: (float(abs(fn[j == wid].sum() - f_wall) / f_wall) if f_wall > 0 else float("nan"))
            for name, wid in (("top", TOP_WALL_ID), ("bottom", BOTTOM_WALL_ID))}
        return out

    def to_network(self) -> ForceNetwork:
        """The contact network, built with :func:`gnet.network.packing_network`: nodes
        0..N−1 the discs, N the bottom wall, N+1 the top wall; edges the contacts with
        normal force, overlap and stiffness."""
        c = self.contacts
        stiffness = c["stiffness"].to_numpy() if "stiffness" in c else None
        return packing_network(self.pos, self.radius, c["i"].to_numpy(), c["j"].to_numpy(),
                               c["fn"].to_numpy(), box_x=self.box_x,
                               wall_y=(float(self.wall_y[0]), float(self.wall_y[1])),
                               overlap=c["overlap"].to_numpy(), stiffness=stiffness,
                               meta={"source": "gnet.md", "pressure": self.pressure,
                                     "law": self.meta.get("law"),
                                     "pressure_ratio": self.meta.get("pressure_ratio")})

    # ---------------------------------------------------------------- files
    def write(self, directory) -> Path:
        """Write the packing folder (see the module docstring) with
        :func:`gnet.io.gnet_csv.write_gnet_tables`: each file atomically, ``meta.json`` last."""
        parts = pd.DataFrame({"id": np.arange(self.n), "x": self.pos[:, 0], "y": self.pos[:, 1],
                              "radius": self.radius, "theta": self.theta, "vx": self.vel[:, 0],
                              "vy": self.vel[:, 1], "omega": self.omega})
        meta = {"box_x": self.box_x, "box_y": float(self.wall_y[1] - self.wall_y[0]),
                "walls": {"top": float(self.wall_y[0]), "bottom": float(self.wall_y[1])},
                "wall_velocity": {"top": float(self.wall_v[0]), "bottom": float(self.wall_v[1])},
                "pressure": self.pressure, "units": UNITS, **self.meta}
        out = write_gnet_tables(parts, self.contacts, directory, meta)
        # meta.json again, now with the checksums of the tables just written: a folder
        # whose meta.json lacks them (killed in between) is not a checkpoint
        info = json.loads((out / "meta.json").read_text())
        info["checksums"] = {name: _sha256(out / name) for name in CHECKED_FILES}
        write_text(out / "meta.json", json.dumps(info, indent=2, default=json_default))
        return out

    @classmethod
    def read(cls, directory) -> "Packing":
        """Read a packing folder with :func:`gnet.io.gnet_csv.read_gnet_tables` (every check of
        the format; errors are :class:`gnet.io.FileFormatError`). Velocities, θ and ω
        default to 0 when the folder lacks them; ``box_x``, ``walls`` and ``pressure``
        must be in ``meta.json``; the tables must match the ``checksums`` of ``meta.json``
        when it has them (:meth:`write` records them)."""
        # gnet's MD writes compressive forces only: a tensile one means a damaged file
        tables = read_gnet_tables(directory, particle_columns=PARTICLE_EXTRAS,
                                  negative_forces="error")
        meta = tables.meta
        sums = meta.get("checksums", {})
        if not isinstance(sums, dict):
            raise FileFormatError(Path(directory) / "meta.json", "'checksums' is not an object")
        for name, digest in sums.items():
            if name not in CHECKED_FILES or _sha256(Path(directory) / name) != digest:
                raise FileFormatError(Path(directory) / name, "does not match the sha256 in "
                                      "meta.json: edited or damaged after it was written")
        for key in ("version", "box_x", "walls", "pressure"):
            if key not in meta:
                raise FileFormatError(Path(directory) / "meta.json", f"lacks {key!r}; a packing "
                                      "of gnet.md needs version, box_x, walls and pressure")
        parts = tables.particles
        n = len(parts)

        def col(name):
            return parts[name].to_numpy(float) if name in parts else np.zeros(n)

        walls = meta["walls"]
        wv = meta.get("wall_velocity", {"top": 0.0, "bottom": 0.0})
        extra = {k: v for k, v in meta.items() if k not in FILE_KEYS + (
            "box_x", "box_y", "walls", "wall_velocity", "pressure", "units", "checksums")}
        state = State(pos=parts[["x", "y"]].to_numpy(float),
                      vel=np.column_stack([col("vx"), col("vy")]),
                      theta=col("theta"), omega=col("omega"),
                      radius=parts["radius"].to_numpy(float),
                      wall_y=np.array([walls["top"], walls["bottom"]], float),
                      wall_v=np.array([wv["top"], wv["bottom"]], float), box_x=meta["box_x"],
                      time=extra.get("time", 0.0), steps=extra.get("steps", 0))
        return cls(state=state, contacts=tables.contacts, pressure=meta["pressure"], meta=extra)
