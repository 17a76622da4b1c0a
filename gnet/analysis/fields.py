"""Coarse-grained continuum fields of a packing: density, velocity and stress on a grid.

The fields of Goldhirsch (Granular Matter 12, 239, 2010) and Weinhart, Thornton, Luding
& Bokhove (Granular Matter 14, 289, 2012), evaluated as MercuryDPM's MercuryCG evaluates
them, on the same :class:`~gnet.ForceNetwork` in 2D and 3D (one code path: a 2D network
is a grid with one layer in a third direction that no kernel sees).

Fields at a grid point r (sums over particles p and contacts c)
----------------------------------------------------------------
* ``volume_fraction`` Σ_p V_p φ(r − r_p), ``density`` ρ = Σ_p m_p φ(r − r_p);
* with velocities: ``momentum`` j = Σ_p m_p v_p φ, ``velocity`` u = j / ρ (NaN where
  ρ = 0), ``momentum_flux`` Σ_p m_p v_p ⊗ v_p φ and the **kinetic stress**
  σ^k = Σ_p m_p v'_p ⊗ v'_p φ = momentum_flux − ρ u ⊗ u (v' = v − u(r));
* the **contact stress** σ^c_pq(r) = Σ_c (ℓ_c)_p (F_c)_q ψ_c(r): ℓ_c the branch vector
  of contact c (from the centre of i to the centre of j, minimum image; for a wall
  contact, from the particle's centre to its contact point), F_c = f_c n_c − ft_c the
  compressive force of :func:`gnet.analysis.mechanics.moments` (normal force f_c along
  the unit normal n_c, minus the tangential force ``net.ft`` on i), and ψ_c(r) = ∫₀¹
  φ(r − r_A − s ℓ_c) ds the kernel's line integral along the branch (Weinhart et al.
  2012, eq. 30), r_A the segment's start. Σ_c ℓ_c ⊗ F_c is the Love–Weber moment that
  :func:`gnet.analysis.mechanics.moments` sums, so ∫σ^c dV over a domain holding every
  kernel equals mechanics' mean stress × V.
* ``stress`` σ = σ^c + σ^k (σ^c alone without velocities).

Conventions
-----------
* **Compressive stress is positive**, as in :mod:`gnet.analysis.mechanics` (and as in
  MercuryCG's ``ContactStress``, Σ f_P ⊗ r_IP, force on P from I, I to P). Index order:
  gnet's σ_pq is branch ⊗ force, MercuryCG's ``ContactStressXY`` is force_x branch_y,
  the transpose (equal for normal forces only).
* gnet's frame: the compression axis points down (MercuryDPM files are read with that
  coordinate negated, so a σ_xz or j_z read from a ``.stat`` file changes sign).
* Units: density in mass / length^d, stress in force / length^(d−1) (2D: force /
  length), as in mechanics; masses default to ``density`` × the particle volume (π a²
  in 2D, 4π a³ / 3 in 3D), MercuryDPM's masses for ρ = 1.
* Grid: the domain [lo, hi] in each direction is cut into n = ceil((hi − lo) / grid)
  cells and the fields are given at the cell centres lo + (k + ½)(hi − lo)/n, as
  MercuryCG's ``-x lo hi -h grid``. The default domain: the periodic box where the
  network is periodic, else the particles' extent (centres ± radius; the wall surfaces
  along the axis). A periodic direction wraps every kernel.

Kernels (width w, cutoff c)
---------------------------
* ``"gaussian"``: φ(r) = A exp(−r²/2w²) for a distance r ≤ c (default c = 3w), A normalising
  the truncated Gaussian to ∫φ = 1 exactly. Its line integral is MercuryCG's closed form
  (``Gauss::evaluateCGIntegral``): the untruncated Gaussian integrated along the whole
  segment, ½ B(L) [erf(p/√2w) − erf(i/√2w)] exp(−t²/2w²), with i, p the offsets of the
  segment's ends along it and t the distance of r from its line, zero when i > c, p < −c
  or t > c, and B(L) MercuryCG's normalisation (the transverse Gaussian's over its
  truncated integral, over ∫_{−c}^{c+L} erf); ∫ψ = 1 up to e^(−c²/2w²) terms.
* ``"lucy"``: φ(r) = A (1 + 3ρ)(1 − ρ)³, ρ = r/c, for r ≤ c (MercuryCG's Lucy: its
  width is the cutoff, c = w), A = 5/(πc²) in 2D, 105/(16πc³) in 3D; the line integral
  is exact (the segment clipped to the ball, integrated in closed form).
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pandas as pd
from numba import njit

from gnet._files import atomic_path, write_frame
from gnet._validate import as_array, as_positive
from gnet.analysis.mechanics import Contacts, contacts
from gnet.network import WALL_KINDS, ForceNetwork

__all__ = ["Fields", "Grid", "Kernel", "cg_kernel", "coarse_grain", "grid_for", "write_fields"]

_AXES = "xyz"
KERNELS = ("gaussian", "lucy")
#: Lucy's polynomial in ρ = r / c, coefficients of ρ⁰ … ρ⁴ (MercuryCG's order).
LUCY = (1.0, 0.0, -6.0, 8.0, -3.0)


@dataclasses.dataclass(frozen=True)
class Kernel:
    """A coarse-graining kernel: ``name`` ("gaussian" or "lucy"), ``width`` w,
    ``cutoff`` c, the dimension ``dim`` it integrates to 1 in, and its constants:
    ``point`` the prefactor A of φ, ``line`` the transverse prefactor of the Gaussian's
    line integral (Lucy: 0)."""

    name: str
    width: float
    cutoff: float
    dim: int
    point: float
    line: float

    @property
    def code(self) -> int:
        """0 for the Gaussian, 1 for Lucy (the numba kernels' switch)."""
        return KERNELS.index(self.name)


def cg_kernel(name: str = "gaussian", *, w, cutoff=None, dim: int) -> Kernel:
    """The :class:`Kernel` ``name`` of width ``w`` (> 0) in ``dim`` = 2 or 3 dimensions.

    ``cutoff``: the Gaussian's (default 3w, > 0); Lucy's cutoff is its width (a
    different ``cutoff`` is a ValueError)."""
    if name not in KERNELS:
        raise ValueError(f"kernel: expected one of {KERNELS}, got {name!r}")
    if dim not in (2, 3):
        raise ValueError(f"dim: expected 2 or 3, got {dim!r}")
    w = as_positive("w", w)
    if name == "lucy":
        if cutoff is not None and float(cutoff) != w:
            raise ValueError(f"cutoff: Lucy's kernel is cut at its width w = {w:g} (MercuryCG's "
                             f"definition), got cutoff={cutoff!r}; leave cutoff unset")
        poly = sum(k / (n + dim) for n, k in enumerate(LUCY))
        surface = 2 * math.pi if dim == 2 else 4 * math.pi
        return Kernel("lucy", w, w, dim, 1.0 / (surface * poly * w ** dim), 0.0)
    c = 3.0 * w if cutoff is None else as_positive("cutoff", cutoff)
    cw = c / w
    gauss = 1.0 / (math.sqrt(2 * math.pi) * w)
    disc = gauss ** 2 / (1.0 - math.exp(-0.5 * cw ** 2))
    if dim == 2:
        point = disc
        line = gauss / math.erf(cw / math.sqrt(2))
    else:
        point = gauss ** 3 / (math.erf(cw / math.sqrt(2))
                              - math.sqrt(2 / math.pi) * cw * math.exp(-0.5 * cw ** 2))
        line = disc
    return Kernel("gaussian", w, c, dim, point, line)


@dataclasses.dataclass(frozen=True)
class Grid:
    """A regular grid: ``lo``, ``hi`` (d,) the domain, ``n`` (d,) the cells per direction,
    ``period`` (d,) the periodic length of each direction (NaN if not periodic).
    ``coords`` are the cell centres, ``spacing`` the cell sizes, ``cell_volume`` their
    product."""

    lo: np.ndarray
    hi: np.ndarray
    n: np.ndarray
    period: np.ndarray

    @property
    def spacing(self) -> np.ndarray:
        return (self.hi - self.lo) / self.n

    @property
    def coords(self) -> tuple[np.ndarray, ...]:
        return tuple(self.lo[k] + (np.arange(self.n[k]) + 0.5) * self.spacing[k]
                     for k in range(self.lo.size))

    @property
    def cell_volume(self) -> float:
        return float(np.prod(self.spacing))

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(int(v) for v in self.n)


def _default_domain(net: ForceNetwork, particle: np.ndarray) -> np.ndarray:
    """(d, 2) the default domain: the periodic box [min, min + L] where periodic, else the
    particles' extent, widened to the wall nodes along the axis."""
    pos, a = net.pos[particle], net.radius[particle]
    lo, hi = (pos - a[:, None]).min(axis=0), (pos + a[:, None]).max(axis=0)
    walls = ~particle
    if walls.any():
        ax = net.axis
        lo[ax] = min(lo[ax], net.pos[walls, ax].min())
        hi[ax] = max(hi[ax], net.pos[walls, ax].max())
    for k, length in enumerate(net.box):
        if np.isfinite(length):
            start = 0.0 if (pos[:, k].min() >= 0 and pos[:, k].max() <= length) \
                else float(pos[:, k].min())
            lo[k], hi[k] = start, start + length
    return np.stack([lo, hi], axis=1)


def grid_for(net: ForceNetwork, grid, domain=None) -> Grid:
    """The :class:`Grid` of cell size ``grid`` (a number > 0 or one per direction) over
    ``domain`` ((d, 2) [lo, hi] rows; default: module docstring) for ``net``."""
    dim = net.dim
    try:
        h = np.broadcast_to(np.asarray(grid, dtype=float), (dim,))
    except (TypeError, ValueError):
        h = np.full(1, np.nan)
    if h.shape != (dim,) or not (np.isfinite(h).all() and (h > 0).all()):
        raise ValueError(f"grid: expected a cell size > 0 (one number or {dim}), got {grid!r}")
    particle = ~np.isin(net.kind, WALL_KINDS)
    box = _default_domain(net, particle) if domain is None else \
        as_array("domain", domain, shape=(dim, 2))
    if not (box[:, 1] > box[:, 0]).all():
        raise ValueError(f"domain: every row must be [lo, hi] with lo < hi, got {box.tolist()}")
    n = np.maximum(1, np.ceil((box[:, 1] - box[:, 0]) / h - 1e-9)).astype(np.int64)
    return Grid(box[:, 0].copy(), box[:, 1].copy(), n, net.box.astype(float))


@dataclasses.dataclass(frozen=True)
class Fields:
    """Coarse-grained fields on a :class:`Grid` (module docstring for the definitions).

    Arrays are indexed by grid cell last: scalars ``(*shape)``, vectors ``(d, *shape)``,
    tensors ``(d, d, *shape)``; ``velocity``, ``momentum``, ``momentum_flux`` and ``kinetic_stress``
    are None without velocities. ``grid``, ``kernel``: what they were evaluated with.
    """

    grid: Grid
    kernel: Kernel
    volume_fraction: np.ndarray
    density: np.ndarray
    contact_stress: np.ndarray
    momentum: np.ndarray | None = None
    velocity: np.ndarray | None = None
    momentum_flux: np.ndarray | None = None
    kinetic_stress: np.ndarray | None = None

    @property
    def stress(self) -> np.ndarray:
        """σ = σ^c + σ^k (σ^c without velocities), ``(d, d, *shape)``."""
        if self.kinetic_stress is None:
            return self.contact_stress
        return self.contact_stress + self.kinetic_stress

    def to_frame(self) -> pd.DataFrame:
        """One row per grid point: ``x``, ``y`` (, ``z``), ``volume_fraction``,
        ``density``, ``u_x`` … (with velocities), ``s_xx``, ``s_xy``, … (all d² components
        of σ), ``sc_xx`` … (σ^c) and ``sk_xx`` … (σ^k, with velocities); kernel and grid
        in ``attrs``."""
        dim = self.grid.lo.size
        mesh = np.meshgrid(*self.grid.coords, indexing="ij")
        cols = {_AXES[k]: mesh[k].ravel() for k in range(dim)}
        cols["volume_fraction"] = self.volume_fraction.ravel()
        cols["density"] = self.density.ravel()
        if self.velocity is not None:
            cols.update({f"u_{_AXES[k]}": self.velocity[k].ravel() for k in range(dim)})
        named = [("s", self.stress), ("sc", self.contact_stress), ("sk", self.kinetic_stress)]
        for prefix, tensor in named:
            if tensor is None:
                continue
            for p in range(dim):
                for q in range(dim):
                    cols[f"{prefix}_{_AXES[p]}{_AXES[q]}"] = tensor[p, q].ravel()
        df = pd.DataFrame(cols)
        df.attrs.update(kernel=self.kernel.name, w=self.kernel.width, cutoff=self.kernel.cutoff,
                        grid_n=[int(v) for v in self.grid.n], lo=self.grid.lo.tolist(),
                        hi=self.grid.hi.tolist())
        return df

    def profile(self, axis: int) -> pd.DataFrame:
        """The :meth:`to_frame` columns averaged over the grid planes normal to ``axis``
        (e.g. ``net.axis``: the depth profile), one row per cell centre along it."""
        dim = self.grid.lo.size
        if axis not in range(dim):
            raise ValueError(f"axis: expected 0..{dim - 1}, got {axis!r}")
        df = self.to_frame()
        others = [_AXES[k] for k in range(dim) if k != axis]
        out = df.drop(columns=others).groupby(_AXES[axis], as_index=False).mean()
        out.attrs.update(df.attrs)
        return out

    def to_xarray(self):
        """An ``xarray.Dataset`` (needs the optional ``xarray``: ``pip install
        'gnet[fields]'``), one variable per frame column of :meth:`to_frame`."""
        try:
            import xarray as xr
        except ImportError as exc:
            raise ImportError("to_xarray: xarray is not installed; pip install 'gnet[fields]' "
                              "or write Parquet/CSV with write_fields") from exc
        df = self.to_frame()
        dims = list(_AXES[: self.grid.lo.size])
        ds = xr.Dataset.from_dataframe(df.set_index(dims))
        ds.attrs.update({k: np.asarray(v) if isinstance(v, list) else v
                         for k, v in df.attrs.items()})
        return ds


def write_fields(fields: Fields, path) -> Path:
    """Write ``fields`` to ``path`` atomically: ``.parquet`` or ``.csv`` (the
    :meth:`Fields.to_frame` table), ``.nc`` (netCDF through xarray, optional)."""
    path = Path(path)
    if path.suffix == ".csv":
        return write_frame(fields.to_frame(), path, index=False)
    if path.suffix == ".parquet":
        with atomic_path(path) as tmp:
            fields.to_frame().to_parquet(tmp, index=False)
        return path
    if path.suffix == ".nc":
        ds = fields.to_xarray()
        with atomic_path(path) as tmp:
            ds.to_netcdf(tmp)
        return path
    raise ValueError(f"path: expected a .parquet, .csv or .nc file, got {str(path)!r}")


# ---------------------------------------------------------------- numba kernels
@njit(cache=True)
def _point_value(code, r2, w, c, pref):
    """φ at squared distance r2 (0 beyond the cutoff)."""
    if r2 > c * c:
        return 0.0
    if code == 0:
        return pref * math.exp(-r2 / (2.0 * w * w))
    rho = math.sqrt(r2) / c
    return pref * (1.0 + 3.0 * rho) * (1.0 - rho) ** 3


@njit(cache=True)
def _gauss_norm(length, w, c):
    """MercuryCG's ∫_{−c}^{c+L} erf(x / √2w) dx, the Gaussian line integral's normaliser."""
    s = math.sqrt(2.0) * w
    b, a = c + length, -c
    return (b * math.erf(b / s) + s / math.sqrt(math.pi) * math.exp(-(b / s) ** 2)
            - a * math.erf(a / s) - s / math.sqrt(math.pi) * math.exp(-(a / s) ** 2))


@njit(cache=True)
def _lucy_antiderivative(u, t2):
    """∫ Σ_k LUCY_k (t² + u²)^(k/2) du at u, without the arcsinh term (see _lucy_line)."""
    root = math.sqrt(u * u + t2)
    return (u - 6.0 * (u ** 3 / 3.0 + t2 * u) + 8.0 * u * root * (2.0 * u * u + 5.0 * t2) / 8.0
            - 3.0 * (u ** 5 / 5.0 + 2.0 / 3.0 * u ** 3 * t2 + t2 * t2 * u))


@njit(cache=True)
def _lucy_line(i_n, p_n, t2, c, length, pref):
    """Lucy's exact line integral: the segment [i_n, p_n] clipped to the ball of radius c
    at transverse distance² t2, over its length."""
    reach2 = c * c - t2
    if reach2 <= 0.0:
        return 0.0
    reach = math.sqrt(reach2)
    lo, hi = max(i_n, -reach) / c, min(p_n, reach) / c
    if hi <= lo:
        return 0.0
    t2n = t2 / (c * c)
    value = _lucy_antiderivative(hi, t2n) - _lucy_antiderivative(lo, t2n)
    if t2n > 1e-24:
        t = math.sqrt(t2n)
        value += 8.0 * 3.0 / 8.0 * t2n * t2n * (math.asinh(hi / t) - math.asinh(lo / t))
    return pref * value * c / length


@njit(cache=True)
def _line_value(code, i_n, p_n, t2, length, w, c, pref, line):
    """ψ of a segment of length ``length`` at a point whose offsets along it are i_n (start)
    and p_n (end) and whose squared distance from its line is t2 (MercuryCG's exits)."""
    if i_n > c or p_n < -c or t2 > c * c:
        return 0.0
    if code == 1:
        return _lucy_line(i_n, p_n, t2, c, length, pref)
    s = math.sqrt(2.0) * w
    return (line * 0.5 / _gauss_norm(length, w, c) * (math.erf(p_n / s) - math.erf(i_n / s))
            * math.exp(-t2 / (2.0 * w * w)))


@njit(cache=True)
def _index_range(x_min, x_max, reach, lo, h, n, periodic):
    """Grid indices [k0, k1) of the cell centres in (x_min − reach, x_max + reach], as
    MercuryCG's loop bounds; unclipped in a periodic direction (indices wrap), clipped
    to [0, n) otherwise."""
    k0 = int(math.floor((x_min - reach - lo) / h - 0.5)) + 1
    k1 = int(math.floor((x_max + reach - lo) / h - 0.5)) + 1
    if not periodic:
        k0, k1 = max(k0, 0), min(k1, n)
    return k0, k1


@njit(cache=True)
def _accumulate(start, end, weight, lo, h, n, period, code, w, c, pref, line, segment, out):
    """Add weight_e × φ (points: ``segment`` False, at ``start``) or × ψ (segments from
    ``start`` to ``end``; φ at ``start`` for a segment of length 0, as MercuryCG) of every
    item e to ``out`` (nx, ny, nz, K); 3 columns always (a 2D grid has nz = 1 and zero
    third coordinates)."""
    for e in range(start.shape[0]):
        a, b = start[e], end[e]
        ranges = np.empty((3, 2), np.int64)
        for k in range(3):
            ranges[k, 0], ranges[k, 1] = _index_range(min(a[k], b[k]), max(a[k], b[k]), c,
                                                      lo[k], h[k], n[k], period[k] > 0)
        d = b - a
        length = math.sqrt(d[0] ** 2 + d[1] ** 2 + d[2] ** 2)
        for ix in range(ranges[0, 0], ranges[0, 1]):
            x = lo[0] + (ix + 0.5) * h[0]
            for iy in range(ranges[1, 0], ranges[1, 1]):
                y = lo[1] + (iy + 0.5) * h[1]
                for iz in range(ranges[2, 0], ranges[2, 1]):
                    z = lo[2] + (iz + 0.5) * h[2]
                    pa0, pa1, pa2 = a[0] - x, a[1] - y, a[2] - z
                    if segment and length > 0.0:
                        pb0, pb1, pb2 = b[0] - x, b[1] - y, b[2] - z
                        i_n = (pa0 * d[0] + pa1 * d[1] + pa2 * d[2]) / length
                        p_n = (pb0 * d[0] + pb1 * d[1] + pb2 * d[2]) / length
                        t2 = max(pb0 * pb0 + pb1 * pb1 + pb2 * pb2 - p_n * p_n, 0.0)
                        val = _line_value(code, i_n, p_n, t2, length, w, c, pref, line)
                    else:
                        val = _point_value(code, pa0 * pa0 + pa1 * pa1 + pa2 * pa2, w, c, pref)
                    if val == 0.0:
                        continue
                    jx, jy, jz = ix % n[0], iy % n[1], iz % n[2]
                    for q in range(weight.shape[1]):
                        out[jx, jy, jz, q] += weight[e, q] * val


# ---------------------------------------------------------------- the stages
@dataclasses.dataclass(frozen=True)
class Items:
    """What the kernels spread: ``start``, ``end`` (M, d) (points: end = start), ``weight``
    (M, K) per item."""

    start: np.ndarray
    end: np.ndarray
    weight: np.ndarray


def particle_items(net: ForceNetwork, particle: np.ndarray, mass, velocity) -> Items:
    """Per particle: V, m (and m v, m v ⊗ v with velocities), at its centre."""
    dim = net.dim
    cols = [particle_volume(net, particle), mass]
    if velocity is not None:
        v = velocity[particle]
        cols += [mass * v[:, k] for k in range(dim)]
        cols += [mass * v[:, p] * v[:, q] for p in range(dim) for q in range(dim)]
    pos = net.pos[particle]
    return Items(pos, pos, np.stack(cols, axis=1))


def contact_items(net: ForceNetwork, geometry: Contacts, contact_points) -> Items:
    """Per contact: the segment ℓ_c (centre to centre, or centre to the wall contact
    point) and the d² components ℓ_p F_q of its Love–Weber moment."""
    wall, n = geometry.wall, geometry.normal
    wi, wj = wall[net.i], wall[net.j]
    start = np.where(wi[:, None], net.pos[net.j] - geometry.branch, net.pos[net.i])
    end = start + geometry.branch
    if contact_points is not None:
        cp = as_array("contact_points", contact_points, shape=(net.n_edges, net.dim),
                      finite=False)
        use = (wi | wj) & np.isfinite(cp).all(axis=1)
        start = np.where((use & wi)[:, None], cp, start)
        end = np.where((use & wj)[:, None], cp, end)
    force = net.force[:, None] * n
    if net.ft is not None:
        force = force - net.ft
    arm = end - start
    dim = net.dim
    moment = arm[:, :, None] * force[:, None, :]
    return Items(start, end, moment.reshape(-1, dim * dim))


def _as3(x: np.ndarray) -> np.ndarray:
    """(M, d) → (M, 3) float64, zero third column in 2D."""
    out = np.zeros((x.shape[0], 3))
    out[:, : x.shape[1]] = x
    return out


def spread(items: Items, grid: Grid, kern: Kernel, *, segment: bool) -> np.ndarray:
    """Σ_e weight_e φ_e (or ψ_e) on ``grid``: ``(K, *grid.shape)``, divided by nothing (the
    kernels are densities)."""
    dim = grid.lo.size
    n3 = np.ones(3, np.int64)
    n3[:dim] = grid.n
    lo3, h3, per3 = np.zeros(3), np.ones(3), np.zeros(3)
    lo3[:dim], h3[:dim] = grid.lo, grid.spacing
    per3[:dim] = np.where(np.isfinite(grid.period), grid.period, 0.0)
    start, end = _as3(items.start), _as3(items.end)
    if dim == 2:
        lo3[2], h3[2] = -0.5, 1.0
    out = np.zeros((*n3, items.weight.shape[1]))
    _accumulate(start, end, np.ascontiguousarray(items.weight), lo3, h3, n3, per3, kern.code,
                kern.width, kern.cutoff, kern.point, kern.line, segment, out)
    return np.moveaxis(out.reshape(*grid.shape, -1), -1, 0)


def _wrapped(items: Items, grid: Grid) -> Items:
    """Items with their start moved into [lo, lo + L) of every periodic direction (the
    end moved with it)."""
    shift = np.zeros_like(items.start)
    for k, length in enumerate(grid.period):
        if np.isfinite(length):
            shift[:, k] = -length * np.floor((items.start[:, k] - grid.lo[k]) / length)
    return Items(items.start + shift, items.end + shift, items.weight)


def _check_periodic(grid: Grid) -> None:
    """A periodic direction must be gridded over its whole period (its cells then stand
    for every image; a kernel wider than the period adds up its images)."""
    for k, length in enumerate(grid.period):
        if np.isfinite(length) and not np.isclose(grid.hi[k] - grid.lo[k], length, rtol=1e-9,
                                                  atol=0):
            raise ValueError(f"domain: {_AXES[k]} is periodic with period {length:g}; the grid "
                             f"must span it whole (got {grid.lo[k]:g} to {grid.hi[k]:g})")


def particle_volume(net: ForceNetwork, particle: np.ndarray) -> np.ndarray:
    """π a² (2D) or 4π a³ / 3 (3D) of the ``particle`` nodes."""
    return (math.pi if net.dim == 2 else 4 * math.pi / 3) * net.radius[particle] ** net.dim


def _masses(net: ForceNetwork, particle, mass, density) -> np.ndarray:
    """(particles,) masses: ``mass`` given for every node or every particle, else
    ``density`` × the particle volume."""
    if mass is None:
        return as_positive("density", density) * particle_volume(net, particle)
    if np.size(mass) == net.n_nodes:
        return as_array("mass", mass, shape=(net.n_nodes,), positive=True)[particle]
    return as_array("mass", mass, shape=(int(particle.sum()),), positive=True)


def _velocities(net: ForceNetwork, velocity, particle) -> np.ndarray | None:
    """(N, d) velocities (walls 0), from an (N, d) or (particles, d) array, or None."""
    if velocity is None:
        return None
    v = np.asarray(velocity, dtype=float)
    full = np.zeros((net.n_nodes, net.dim))
    if v.shape == (int(particle.sum()), net.dim):
        full[particle] = v
    else:
        full[:] = as_array("velocity", v, shape=(net.n_nodes, net.dim))
    if not np.isfinite(full).all():
        raise ValueError("velocity: expected finite velocities, got NaN or inf")
    return full


def coarse_grain(net: ForceNetwork, *, w, grid, kernel: str = "gaussian", cutoff=None,
                 domain=None, velocity="file", mass=None, density: float = 1.0,
                 contact_points=None) -> Fields:
    """Coarse-grained density, velocity and stress fields of a packing network.

    Parameters
    ----------
    net : ForceNetwork
        A packing (radii, contact forces; compressive positive), 2D or 3D, walls allowed.
    w : float
        Kernel width (> 0; the Gaussian's standard deviation per direction, Lucy's
        cutoff), in the network's length units.
    grid : float or (d,) float
        Cell size (> 0): n = ceil(extent / grid) cells per direction (module docstring).
    kernel : {"gaussian", "lucy"}
    cutoff : float, optional
        The Gaussian's cutoff (default 3w).
    domain : (d, 2) float, optional
        [lo, hi] per direction (default: the periodic box, else the packing's extent).
    velocity : (N, d) or (particles, d) float, "file" or None
        Particle velocities in gnet's frame (axis down); walls take 0. "file" (default):
        the velocities the reader found in the file, ``net.meta["velocity"]`` (LAMMPS
        ``vx vy vz``), none when it has none; None: no velocity fields.
    mass : (N,) or (particles,) float, optional
        Particle masses (default ``density`` × particle volume).
    density : float
        Material density for the default masses (1).
    contact_points : (E, d) float, optional
        Contact point of each wall contact (rows of other contacts and NaN rows are
        ignored); default: the foot of the particle's centre on the wall node's plane,
        as :func:`gnet.analysis.mechanics.moments` uses. MercuryDPM's is the centre minus
        (a − δ/2) n, the ``.fstat`` ``cx cy cz``.

    Returns
    -------
    Fields
        Arrays on the :class:`Grid` (``Fields.to_frame()`` for a tidy table).
    """
    if not isinstance(net, ForceNetwork):
        raise TypeError(f"net: expected a ForceNetwork, got {type(net).__name__}")
    geometry = contacts(net)
    kern = cg_kernel(kernel, w=w, cutoff=cutoff, dim=net.dim)
    g = grid_for(net, grid, domain)
    particle = ~geometry.wall
    if isinstance(velocity, str):
        if velocity != "file":
            raise ValueError(f"velocity: expected an array, 'file' or None, got {velocity!r}")
        velocity = (net.meta or {}).get("velocity")
    vel = _velocities(net, velocity, particle)
    m = _masses(net, particle, mass, density)
    pts = _wrapped(particle_items(net, particle, m, vel), g)
    segs = contact_items(net, geometry, contact_points)
    _check_periodic(g)
    point_fields = spread(pts, g, kern, segment=False)
    stress = spread(_wrapped(segs, g), g, kern, segment=True)
    return _assemble(g, kern, point_fields, stress, vel is not None)


def _assemble(g: Grid, kern: Kernel, point_fields, stress, moving: bool) -> Fields:
    """The :class:`Fields` from the spread sums: V, m (, m v, m v v) and ℓ F."""
    dim = g.lo.size
    shape = g.shape
    contact = stress.reshape(dim, dim, *shape)
    rho = point_fields[1]
    if not moving:
        return Fields(g, kern, point_fields[0], rho, contact)
    j = point_fields[2:2 + dim]
    flux = point_fields[2 + dim:].reshape(dim, dim, *shape)
    with np.errstate(invalid="ignore", divide="ignore"):
        u = np.where(rho > 0, j / np.where(rho > 0, rho, 1.0), np.nan)
    kinetic = flux - np.where(rho > 0, rho, 0.0) * np.nan_to_num(u)[:, None] * \
        np.nan_to_num(u)[None, :]
    return Fields(g, kern, point_fields[0], rho, contact, j, u, flux, kinetic)
