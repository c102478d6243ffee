"""Parameters of the variational shear-band model, as frozen and validated dataclasses.

Lengths are in millimetres and carry ``_mm`` in their names. Every invalid value raises
:class:`shearzone.errors.InputError` with a message that names the parameter.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Literal

import numpy as np

from shearzone.errors import InputError

#: Default stencil range K (offsets |di|, |dj| <= K with gcd 1), from the convergence study in
#: ``bench/study_model.py``: K = 3 is the smallest K that brings the narrow band within 0.01 R_c of
#: the continuum solution for every H/R_c in 0.1..0.7 at d <= R_c / 200 (max error 0.009; K = 2:
#: 0.029, K = 1: 0.10, locked to the vertical; K = 5: 0.005 at 2.5 times the cost per band).
DEFAULT_STENCIL = 3

#: Fewest lattice sites allowed between the axis and the split.
MIN_SITES_ACROSS_SPLIT = 10

#: Path-lattice sites across the split radius from which the narrow band's surface radius is
#: measured within 0.01 R_c of the continuum ray solver (``bench/bench_stability_model.py``,
#: H = 0.4 R_c, K = 3: 200, 100 and 37.5 sites within 0.009 R_c; 20 and 10 sites 0.012 R_c off,
#: unflagged until 2026-12-18). A coarser lattice is warned of and marked in model.nc
#: (``coarse_lattice = 1``): its answer is not verified to that accuracy.
VERIFIED_SITES_ACROSS_SPLIT = 37.5

#: Largest path-lattice spacing d / m the default refinement allows (mm), from
#: ``bench/bench_model_convergence.py`` (smooth field, calibrated reading, K = 3, the paper's cell
#: R_c = 75 mm): at d = 2 mm, m = 1 (spacing 2 mm) misses the partial-slip omega0 by 20-50 %
#: against m = 3 (0.60 / 0.75 at H = 0.27 R_c, P = P0, mu_rel = 0.3; 0.18 / 0.28 at H = 0.5 R_c,
#: P = 0); m = 2 (1 mm) is within the criterion of m = 3, and m = 3 of (m, K) = (5, 5) there
#: (0.675 / 0.754 / 0.795; 0.274 / 0.278 / 0.292). At d = 0.5 mm, m = 1 (0.5 mm) is within the
#: criterion of m = 2 (question 2 of that benchmark): the spacing, not m, is what converges.
MAX_SPACING_MM = 1.0

#: Largest refinement allowed.
MAX_REFINE = 9


def default_refine(grain_diameter_mm: float, strength_field: str = "smooth") -> int:
    """The default refinement m: the coarsest with spacing d / m <= :data:`MAX_SPACING_MM`
    (at most :data:`MAX_REFINE`); 1 for the site field, whose strengths live on the lattice."""
    if strength_field == "site":
        return 1
    return int(min(MAX_REFINE, max(1, math.ceil(grain_diameter_mm / MAX_SPACING_MM - 1e-9))))


DistributionKind = Literal["uniform", "truncnorm", "exponential", "gamma", "tabulated"]
RenewalRule = Literal["path", "neighbours"]
EdgeRule = Literal["exact", "trapezoid"]
BoundaryRule = Literal["edge", "site"]
StrengthField = Literal["grain", "smooth", "site"]


def _finite(name: str, value: float) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise InputError(f"{name} must be finite, got {value!r}")
    return v


def _positive_int(name: str, value: int, *, allow_zero: bool = False) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise InputError(f"{name} must be an integer, got {value!r}")
    if value < 0 or (value == 0 and not allow_zero):
        kind = "a non-negative" if allow_zero else "a positive"
        raise InputError(f"{name} must be {kind} integer, got {value}")
    return int(value)


@dataclass(frozen=True)
class StrengthDistribution:
    """The distribution P(mu) of the random site strengths (bulk friction, dimensionless).

    Parameters
    ----------
    kind : {"uniform", "truncnorm", "exponential", "gamma", "tabulated"}
        ``uniform``: on [`low`, `high`). ``truncnorm``: normal of `mean`, `std` truncated to
        [`low`, `high`]. ``exponential``: `low` + Exp(`scale`). ``gamma``: the one-parameter
        family of shape `shape` and mean `mean` (density ~ mu**(shape - 1) exp(-shape mu / mean);
        shape 1 is the exponential, the coefficient of variation is 1 / sqrt(shape), shape 3 has
        the coefficient of variation of a uniform on [0, 2 mean), large shapes approach a
        constant). ``tabulated``: a histogram with bin `edges` and relative `weights`, uniform
        within each bin.
    low, high : float
        Support limits (``high`` may be ``inf`` for ``truncnorm``; unused by ``exponential`` and
        ``tabulated``, except that ``low`` is the shift of ``exponential``).
    mean, std : float
        Of the untruncated normal (``truncnorm``); `mean` is also the mean of ``gamma``.
    shape : float
        Shape parameter of ``gamma`` (> 0).
    scale : float
        Mean excess over `low` (``exponential`` only).
    edges, weights : tuple of float
        Histogram (``tabulated`` only); ``len(edges) == len(weights) + 1``.

    Notes
    -----
    The default, gamma of shape 1 and mean 1 (the exponential), is the shape selected by
    ``bench/bench_model_calibration.py`` on no-slip (rough-bottom) zone widths, with the renewal
    radius 1 of :class:`FluctuationParameters`, by a rule committed before its runs; it holds more
    of the published claims than the literal reading (``bench/bench_model_claims.py``). The
    literal reading of Török et al. (2007), uniform on [0, 1) with the band's grains renewed, is
    ``kind="uniform"`` with ``renewal="path"``. The paper's own P(mu) (its reference Shaebani et
    al. 2008) is not available. Negative support is rejected (a negative friction would make a
    path gain by running through a site).
    """

    kind: DistributionKind = "gamma"
    low: float = 0.0
    high: float = 1.0
    mean: float = 1.0
    std: float = 0.3
    scale: float = 1.0
    shape: float = 1.0
    edges: tuple[float, ...] = ()
    weights: tuple[float, ...] = ()

    def __post_init__(self) -> None:
        if self.kind not in ("uniform", "truncnorm", "exponential", "gamma", "tabulated"):
            raise InputError(
                f"distribution must be uniform, truncnorm, exponential, gamma or tabulated, "
                f"got {self.kind!r}"
            )
        low = float(self.low)
        high = float(self.high)
        if math.isnan(low) or math.isnan(high) or math.isinf(low):
            raise InputError("distribution limits must be numbers (low finite)")
        if self.kind == "uniform":
            if not math.isfinite(high) or high <= low:
                raise InputError(f"uniform distribution needs low < high, got [{low}, {high})")
            if low < 0:
                raise InputError(
                    f"distribution has negative support (low = {low}); mu must be >= 0"
                )
        elif self.kind == "truncnorm":
            _finite("distribution mean", self.mean)
            if not _finite("distribution std", self.std) > 0:
                raise InputError(f"truncnorm std must be positive, got {self.std}")
            if high <= low:
                raise InputError(f"truncnorm needs low < high, got [{low}, {high}]")
            if low < 0:
                raise InputError(
                    f"distribution has negative support (low = {low}); mu must be >= 0"
                )
        elif self.kind == "gamma":
            if not _finite("distribution shape", self.shape) > 0:
                raise InputError(f"gamma shape must be positive, got {self.shape}")
            if not _finite("distribution mean", self.mean) > 0:
                raise InputError(f"gamma mean must be positive, got {self.mean}")
        elif self.kind == "exponential":
            if not _finite("distribution scale", self.scale) > 0:
                raise InputError(f"exponential scale must be positive, got {self.scale}")
            if low < 0:
                raise InputError(
                    f"distribution has negative support (low = {low}); mu must be >= 0"
                )
        else:
            edges = np.asarray(self.edges, dtype=float)
            weights = np.asarray(self.weights, dtype=float)
            if edges.ndim != 1 or edges.size < 2 or weights.size != edges.size - 1:
                raise InputError("tabulated distribution needs n + 1 edges and n weights")
            if not (np.all(np.isfinite(edges)) and np.all(np.diff(edges) > 0)):
                raise InputError("tabulated distribution edges must be finite and increasing")
            if edges[0] < 0:
                raise InputError(
                    f"distribution has negative support (first edge {edges[0]}); mu must be >= 0"
                )
            if not (np.all(weights >= 0) and weights.sum() > 0 and np.all(np.isfinite(weights))):
                raise InputError("tabulated distribution weights must be >= 0 with a positive sum")
            object.__setattr__(self, "edges", tuple(float(e) for e in edges))
            object.__setattr__(self, "weights", tuple(float(w) for w in weights))

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """Draw `n` strengths from `rng` (float64 array, all >= 0)."""
        if self.kind == "uniform":
            return rng.uniform(self.low, self.high, n)
        if self.kind == "exponential":
            return self.low + rng.exponential(self.scale, n)
        if self.kind == "gamma":
            return rng.gamma(self.shape, self.mean / self.shape, n)
        if self.kind == "truncnorm":
            from scipy.special import ndtr, ndtri

            a = ndtr((self.low - self.mean) / self.std)
            b = ndtr((self.high - self.mean) / self.std) if math.isfinite(self.high) else 1.0
            u = rng.uniform(a, b, n)
            x = self.mean + self.std * ndtri(u)
            return np.clip(x, self.low, self.high)
        edges = np.asarray(self.edges)
        w = np.asarray(self.weights)
        k = rng.choice(w.size, size=n, p=w / w.sum())
        u = rng.uniform(0.0, 1.0, n)
        return edges[k] + u * (edges[k + 1] - edges[k])

    def mean_value(self) -> float:
        """The mean strength <mu> (by a large seeded sample for truncnorm, exact otherwise)."""
        if self.kind == "uniform":
            return 0.5 * (self.low + self.high)
        if self.kind == "exponential":
            return self.low + self.scale
        if self.kind == "gamma":
            return float(self.mean)
        if self.kind == "tabulated":
            e = np.asarray(self.edges)
            w = np.asarray(self.weights)
            return float(np.sum(w * 0.5 * (e[1:] + e[:-1])) / w.sum())
        return float(self.sample(np.random.default_rng(0), 200_000).mean())

    def describe(self) -> str:
        """A one-line text form for file attributes."""
        if self.kind == "uniform":
            return f"uniform[{self.low:g}, {self.high:g})"
        if self.kind == "exponential":
            return f"{self.low:g} + exponential(scale={self.scale:g})"
        if self.kind == "gamma":
            return f"gamma(shape={self.shape:g}, mean={self.mean:g})"
        if self.kind == "truncnorm":
            return f"truncnorm(mean={self.mean:g}, std={self.std:g}, [{self.low:g}, {self.high:g}])"
        return f"tabulated(edges={list(self.edges)}, weights={list(self.weights)})"


@dataclass(frozen=True)
class ModelParameters:
    """Geometry, friction and lattice of the model (all lengths in mm).

    Parameters
    ----------
    fill_height_mm : float
        Filling height H; 0 < H < R.
    cell_radius_mm : float
        Cell radius R (the lattice ends there).
    split_radius_mm : float
        Split radius R_c (the band starts at (R_c, 0)); 0 < R_c < R.
    pressure_ratio : float
        P / P0 with P0 = rho g H; the load is p(h) = (H - h) + pressure_ratio * H (>= 0).
    grain_diameter_mm : float
        Grain diameter d: the size of the cells that carry the random strengths (and, for the
        ``site`` field, the lattice spacing, as in the paper). Rounded so that R_c and H hold a
        whole number of grains; at least ``MIN_SITES_ACROSS_SPLIT`` grains across R_c and 2
        across H.
    mu_rel : float
        Bottom-row friction factor mu_bottom / mu_bulk (>= 0): bottom sites carry mu_rel times
        their drawn strength.
    wall_mu_rel : float
        Side-wall friction factor: sites of the column r = R carry it times their strength.
    stencil : int
        K: moves to every offset (di, dj) with |di|, |dj| <= K and gcd(|di|, |dj|) = 1.
        K = 1 is the paper's 8-neighbour lattice.
    edge_rule : {"exact", "trapezoid"}
        Cost of a lattice move: the dissipation integral along the segment with the strength
        interpolated linearly (default), or the trapezoid rule of the end-site weights
        (see :mod:`shearzone.model.lattice`).
    boundary_rule : {"edge", "site"}
        Where mu_rel (and wall_mu_rel) act. ``edge`` (default): on moves *along* the bottom row
        (the wall column) only; a move that leaves the bottom runs through bulk material at bulk
        strength. ``site``: bottom-row sites (grains) carry mu_rel times their strength; with
        the ``site`` field the edge cost interpolates it along every move touching the bottom,
        so a long K-stencil move out of the split is cheapened over K rows (a lattice artefact
        measured in the study).
    strength_field : {"smooth", "grain", "site"}
        Where the random strengths live. ``smooth`` (default): one strength per grain, at the
        grain centres (r, h) = (I d, J d), interpolated bilinearly in between, and a move pays
        the exact dissipation integral of that field along its segment; the path lattice
        (spacing d / `refine`) and the stencil K are then numerics that converge at fixed d
        (bench/bench_model_convergence.py). ``grain``: piecewise-constant square cells of side
        d (cell columns centred on r = 0, d, 2d, ..., rows the layers [0, d), [d, 2d), ...);
        its optimal paths squeeze through cell corners, so it converges slowly in m and K in
        the slip regime (measured). ``site``: the paper's lattice, one strength per lattice
        site of spacing d, a move paying the strengths of its two end sites only (``refine``
        must be 1): long K-moves skip the sites between, so K changes the physics.
    refine : int, optional
        m: path-lattice nodes per grain along r and along h (default: the coarsest with spacing
        d / m <= 1 mm for the smooth and grain fields, :func:`default_refine`, so m = 2 at
        d = 2 mm and m = 1 at d <= 1 mm, from bench/bench_model_convergence.py; 1, the only
        value allowed, for the site field).
    """

    fill_height_mm: float = 20.25
    cell_radius_mm: float = 100.0
    split_radius_mm: float = 75.0
    pressure_ratio: float = 0.0
    grain_diameter_mm: float = 2.0
    mu_rel: float = 1.0
    wall_mu_rel: float = 1.0
    stencil: int = DEFAULT_STENCIL
    edge_rule: EdgeRule = "exact"
    boundary_rule: BoundaryRule = "edge"
    strength_field: StrengthField = "smooth"
    refine: int | None = None

    def __post_init__(self) -> None:
        H = _finite("fill_height_mm", self.fill_height_mm)
        R = _finite("cell_radius_mm", self.cell_radius_mm)
        Rc = _finite("split_radius_mm", self.split_radius_mm)
        d = _finite("grain_diameter_mm", self.grain_diameter_mm)
        if R <= 0:
            raise InputError(f"cell_radius_mm must be positive, got {R}")
        if not 0 < Rc < R:
            raise InputError(
                f"split_radius_mm must lie between 0 and cell_radius_mm ({R}), got {Rc}"
            )
        if not 0 < H < R:
            raise InputError(f"fill_height_mm must lie between 0 and cell_radius_mm ({R}), got {H}")
        if _finite("pressure_ratio", self.pressure_ratio) < 0:
            raise InputError(f"pressure_ratio must be >= 0, got {self.pressure_ratio}")
        if d <= 0:
            raise InputError(f"grain_diameter_mm must be positive, got {d}")
        if Rc / d < MIN_SITES_ACROSS_SPLIT:
            raise InputError(
                f"grain_diameter_mm = {d} is too coarse: only {Rc / d:.1f} lattice sites across "
                f"split_radius_mm = {Rc} (need at least {MIN_SITES_ACROSS_SPLIT})"
            )
        if round(H / d) < 2:
            raise InputError(
                f"grain_diameter_mm = {d} is too coarse for fill_height_mm = {H}: "
                "need at least 2 lattice rows across the layer"
            )
        if _finite("mu_rel", self.mu_rel) < 0:
            raise InputError(f"mu_rel must be >= 0, got {self.mu_rel}")
        if _finite("wall_mu_rel", self.wall_mu_rel) < 0:
            raise InputError(f"wall_mu_rel must be >= 0, got {self.wall_mu_rel}")
        k = _positive_int("stencil", self.stencil)
        if k > 10:
            raise InputError(f"stencil must be between 1 and 10, got {k}")
        if self.edge_rule not in ("exact", "trapezoid"):
            raise InputError(f"edge_rule must be 'exact' or 'trapezoid', got {self.edge_rule!r}")
        if self.boundary_rule not in ("edge", "site"):
            raise InputError(f"boundary_rule must be 'edge' or 'site', got {self.boundary_rule!r}")
        if self.strength_field not in ("grain", "smooth", "site"):
            raise InputError(
                f"strength_field must be 'grain', 'smooth' or 'site', got {self.strength_field!r}"
            )
        # None stays None: the default follows d and the field (nodes_per_grain), so that a
        # copy with another grain size (dataclasses.replace) does not carry a stale m
        if self.refine is None:
            return
        m = _positive_int("refine", self.refine)
        if m > MAX_REFINE:
            raise InputError(f"refine must be between 1 and {MAX_REFINE}, got {m}")
        if self.strength_field == "site" and m != 1:
            raise InputError(
                "refine > 1 needs strength_field 'smooth' or 'grain' (site strengths live on the "
                "lattice itself)"
            )

    @property
    def nodes_per_grain(self) -> int:
        """m, the path-lattice nodes per grain: `refine` if given, else :func:`default_refine`."""
        if self.refine is None:
            return default_refine(self.grain_diameter_mm, self.strength_field)
        return int(self.refine)

    @property
    def top_load_mm(self) -> float:
        """hP = P / (rho g) = pressure_ratio * H, in mm of grain column."""
        return self.pressure_ratio * self.fill_height_mm

    @property
    def sites_across_split(self) -> float:
        """Path-lattice sites across the split radius, ``R_c / (d / m)`` (1)."""
        return self.split_radius_mm / self.grain_diameter_mm * self.nodes_per_grain

    @property
    def coarse_lattice(self) -> bool:
        """Fewer sites across the split than :data:`VERIFIED_SITES_ACROSS_SPLIT`."""
        return self.sites_across_split < VERIFIED_SITES_ACROSS_SPLIT * (1 - 1e-9)

    def attrs(self) -> dict[str, float | int | str]:
        """The parameters as netCDF global attributes."""
        out = {k: (float(v) if isinstance(v, float) else v) for k, v in asdict(self).items()}
        out["refine"] = self.nodes_per_grain  # the m used (netCDF has no None)
        out["sites_across_split"] = float(self.sites_across_split)
        out["coarse_lattice"] = int(self.coarse_lattice)
        return out


@dataclass(frozen=True)
class FluctuationParameters:
    """Controls of the fluctuating-band simulation.

    Parameters
    ----------
    bands : int
        Recorded bands in total (shared equally among the chains, at least one per chain).
    burn_in : int
        Bands discarded at the start of every chain.
    seed : int
        Root seed; chain c uses ``np.random.SeedSequence(seed).spawn(chains)[c]``.
    chains : int
        Independent chains (run in parallel; results do not depend on the number of workers).
    distribution : StrengthDistribution
        P(mu) of the initial and renewed strengths.
    renewal : {"path", "neighbours"}
        Which strengths are redrawn after each band: the sites (grains) on the band (``path``,
        Török et al. 2007), or those and their neighbours within `renewal_radius` grains
        (``neighbours``, the default, selected with the gamma shape by the calibration on
        no-slip zones; radius 1: the 8 neighbours).
    renewal_radius : int
        Chebyshev radius, in grains, of the ``neighbours`` renewal (>= 1).
    """

    bands: int = 20_000
    burn_in: int = 1_000
    seed: int = 0
    chains: int = 4
    distribution: StrengthDistribution = field(default_factory=StrengthDistribution)
    renewal: RenewalRule = "neighbours"
    renewal_radius: int = 1

    def __post_init__(self) -> None:
        _positive_int("bands", self.bands)
        _positive_int("burn_in", self.burn_in, allow_zero=True)
        _positive_int("seed", self.seed, allow_zero=True)
        _positive_int("chains", self.chains)
        if self.chains > self.bands:
            raise InputError(f"chains ({self.chains}) must not exceed bands ({self.bands})")
        if not isinstance(self.distribution, StrengthDistribution):
            raise InputError("distribution must be a StrengthDistribution")
        if self.renewal not in ("path", "neighbours"):
            raise InputError(f"renewal must be 'path' or 'neighbours', got {self.renewal!r}")
        r = _positive_int("renewal_radius", self.renewal_radius)
        if r > 5:
            raise InputError(f"renewal_radius must be between 1 and 5 grains, got {r}")

    @property
    def radius(self) -> int:
        """Chebyshev radius of the renewed set around each band grain (0 for ``path``)."""
        return self.renewal_radius if self.renewal == "neighbours" else 0

    def attrs(self) -> dict[str, float | int | str]:
        """The parameters as netCDF global attributes."""
        return {
            "bands": self.bands,
            "burn_in": self.burn_in,
            "seed": self.seed,
            "chains": self.chains,
            "distribution": self.distribution.describe(),
            "distribution_kind": self.distribution.kind,
            **(
                {"mu_shape": float(self.distribution.shape)}
                if self.distribution.kind == "gamma"
                else {}
            ),
            "renewal": self.renewal,
            "renewal_radius": self.radius,
        }
