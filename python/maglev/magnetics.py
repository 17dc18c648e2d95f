"""Saturating magnetic-circuit model of a U-core lifting magnet (EMS or EM-PM hybrid): flux,
flux linkage, co-energy, lift and guidance forces from one co-energy, and measured-like force
tables (:func:`generate_table`) for the spline force law.

The circuit (all SI: A, m, Wb, H, T, A/m, N; ``docs/magnetics.md`` has the derivation)::

    N·i + F_pm = Φ·(R_pm + 1/P_t(c, y)) + l_fe·H(Φ / A_fe)

- ``P_t = P_g + P_σ``: the air permeance [H] seen by the core flux Φ [Wb]. ``P_g = P_pole/2``
  is the two pole gaps in series; ``P_pole(c, y) = P_face(c, y) + P_fringe(c)`` with the
  face permeance of the EMS vehicle data sheet's lateral-offset form (overlap ``w − |y|`` plus the
  offset edges' fringe)::

      P_face = (μ0 l / c)·[w − (2/π)(y·atan(y/c) − (c/2)·ln(1 + y²/c²))]

  and the flank fringe of two pole flanks of height ``h_f`` (Roters' straight-line and
  circular-arc paths of length ``c + π s``)::

      P_fringe = 2·(μ0 l / π)·ln(1 + π h_f / c)

  ``P_σ`` is a gap-independent leakage permeance in parallel with the gap (never a multiplier
  on the gap flux: that breaks the co-energy).
- ``H(B)`` is the iron's anhysteretic B-H curve (:class:`ExponentialSumBH` by default,
  :class:`BrauerBH` as the alternative), iron path length ``l_fe`` and cross-section
  ``A_fe``, carrying the whole core flux Φ (gap plus leakage).
- ``F_pm = B_r h_m / (μ0 μ_rec)`` and ``R_pm = h_m / (μ0 μ_rec A_pm)``: a permanent magnet as
  an mmf source with its own (recoil) reluctance, in series with the iron.

The coil links the whole core flux: ``ψ = N Φ``. The co-energy is the integral of ψ over the
total ampere-turns ``M = N i + F_pm`` from zero (for a PM magnet this includes the magnet's own
co-energy)::

    W′(i, c, y) = ∫ ψ di′   from i′ = −F_pm/N to i      (Gauss–Legendre quadrature)

and the forces are its derivatives at constant current: lift ``F_z = −∂W′/∂c`` (attraction
positive), guidance ``F_y = ∂W′/∂y`` (the lateral force on the magnet; restoring, so negative
for ``y > 0``). Since only ``P_t`` depends on ``c`` and ``y``, these derivatives are exactly
``F_z = −(u²/2)·∂P_t/∂c`` and ``F_y = (u²/2)·∂P_t/∂y`` with ``u = Φ/P_t`` the mmf across the
air permeance; the tests check them against finite differences of the quadrature co-energy,
and reciprocity ``∂F_y/∂c = −∂F_z/∂y``, ``∂F_z/∂i = −∂ψ/∂c`` against finite differences.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from functools import cached_property

import numpy as np

from maglev._validate import count, finite, finite_array, non_negative, positive

MU0 = 4e-7 * math.pi
"""Magnetic constant μ0 [H/m]."""

__all__ = [
    "MU0",
    "BrauerBH",
    "CircuitState",
    "ExponentialSumBH",
    "OperatingPoint",
    "UCoreMagnet",
    "empm_conveyor_magnet",
    "ems_u_magnet",
    "generate_table",
    "load_table",
    "save_table",
    "shipped_table",
]


# ---- the monotone scalar equation of the circuit ------------------------------------------------
def _monotone_root(fun, lo, hi, x0, *, scale, max_iter=200):
    """Root of increasing ``fun`` (returns value and derivative) in ``[lo, hi]`` per element.

    Newton steps, safeguarded by bisection whenever a step leaves the current bracket, so it
    converges for any increasing function with a sign change in the bracket. Stops when every
    step is below 16 ulp of the iterate (or of ``scale``, for roots at 0).
    """
    lo = np.array(lo, dtype=float)
    hi = np.array(hi, dtype=float)
    x = np.array(x0, dtype=float)
    tol = 16.0 * np.finfo(float).eps
    for _ in range(max_iter):
        f, df = fun(x)
        lo = np.where(f <= 0.0, x, lo)
        hi = np.where(f >= 0.0, x, hi)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = f / df
        xn = x - step
        bad = ~np.isfinite(xn) | (xn < lo) | (xn > hi)
        xn = np.where(bad, 0.5 * (lo + hi), xn)
        done = np.abs(xn - x) <= tol * np.maximum(np.abs(x), scale)
        x = xn
        if np.all(done):
            return x
    # Round-off may keep the last ulps moving; accept steps below 1e-10 of the iterate.
    if np.all(np.abs(step) <= 1e-10 * np.maximum(np.abs(x), scale)):  # pragma: no cover
        return x
    raise RuntimeError("magnetic circuit: the flux iteration did not converge")  # pragma: no cover


# ---- B-H curves ---------------------------------------------------------------------------------
def _float_tuple(name: str, values, unit: str) -> tuple[float, ...]:
    try:
        items = tuple(values)
    except TypeError:
        raise TypeError(f"{name} = {values!r}: must be a sequence of numbers [{unit}]") from None
    if not items:
        raise ValueError(f"{name}: must hold at least one value [{unit}]")
    return tuple(positive(f"{name}[{k}]", v, unit) for k, v in enumerate(items))


@dataclass(frozen=True)
class ExponentialSumBH:
    """Anhysteretic sum-of-exponentials B-H curve of hot-rolled structural steel (the default)::

        B(H) = μ0·H + Σ_k B_k·(1 − exp(−H/H_k))        (odd in H)

    About 1.37 / 1.54 / 1.75 T at 1 / 3 / 10 kA/m; initial relative permeability
    ``1 + Σ B_k/(μ0 H_k)`` ≈ 7670; slope μ0 at high field.

    Attributes
    ----------
    h_k : tuple of float
        Field constants H_k [A/m] (> 0); default (101.2, 432.6, 2965, 18159).
    b_k : tuple of float
        Saturation contributions B_k [T] (> 0, same length); default (0.852, 0.486, 0.192, 0.505).
    """

    h_k: tuple[float, ...] = (101.2, 432.6, 2965.0, 18159.0)
    b_k: tuple[float, ...] = (0.852, 0.486, 0.192, 0.505)

    def __post_init__(self) -> None:
        object.__setattr__(self, "h_k", _float_tuple("h_k", self.h_k, "A/m"))
        object.__setattr__(self, "b_k", _float_tuple("b_k", self.b_k, "T"))
        if len(self.h_k) != len(self.b_k):
            raise ValueError(
                f"b_k has {len(self.b_k)} values and h_k {len(self.h_k)}: they must pair up"
            )

    def b(self, h):
        """Flux density B [T] at field ``h`` [A/m] (array-like)."""
        h = np.asarray(h, dtype=float)
        a = np.abs(h)
        s = MU0 * a
        for hk, bk in zip(self.h_k, self.b_k, strict=True):
            s = s - bk * np.expm1(-a / hk)
        return np.sign(h) * s

    def permeability(self, h):
        """Differential permeability dB/dH [H/m] at field ``h`` [A/m]."""
        a = np.abs(np.asarray(h, dtype=float))
        d = np.full_like(a, MU0)
        for hk, bk in zip(self.h_k, self.b_k, strict=True):
            d = d + bk / hk * np.exp(-a / hk)
        return d

    def h(self, b):
        """Field H [A/m] at flux density ``b`` [T] (the inverse of :meth:`b`, by iteration)."""
        b = np.asarray(b, dtype=float)
        r = np.abs(b)

        def fun(x):
            return self.b(x) - r, self.permeability(x)

        # B(H) ≥ μ0 H bounds the root by r/μ0; B is concave in H ≥ 0, so Newton from 0
        # approaches the root monotonically.
        x = _monotone_root(fun, np.zeros_like(r), r / MU0, np.zeros_like(r), scale=1e-300)
        return np.sign(b) * x

    def intersect(self, a, rhs):
        """Intersection of the curve with the load line ``H + a·B = rhs``.

        ``a`` [A/(m·T)] ≥ 0 and ``rhs`` [A/m] broadcast; returns ``(H, B, dB/dH)`` [A/m, T, H/m].
        """
        a, rhs = np.broadcast_arrays(np.asarray(a, float), np.asarray(rhs, float))
        sign = np.sign(rhs)
        r = np.abs(rhs)

        def fun(x):
            return x + a * self.b(x) - r, 1.0 + a * self.permeability(x)

        # a·B ≥ 0 bounds the root by r; the left side is concave in H ≥ 0, so Newton from
        # H = 0 approaches the root monotonically.
        x = _monotone_root(fun, np.zeros_like(r), r, np.zeros_like(r), scale=1e-300)
        return sign * x, sign * self.b(x), self.permeability(x)


@dataclass(frozen=True)
class BrauerBH:
    """Brauer's B-H curve, explicit in B, continued with slope μ0 past its knee::

        H(B) = (k1·exp(k2·B²) + k3)·B                  for |B| ≤ B_knee
        H(B) = H(B_knee) + (|B| − B_knee)/μ0           beyond (odd in B)

    ``B_knee`` (≈ 1.96 T for the defaults) is where the differential reluctivity dH/dB
    reaches 1/μ0; past it Brauer's form would be less permeable than vacuum.

    Attributes
    ----------
    k1 : float
        Coefficient [A/(m·T)] (> 0); default 0.3774 (TEAM problem 13-like steel).
    k2 : float
        Exponent coefficient [1/T²] (> 0); default 2.970.
    k3 : float
        Initial reluctivity part [A/(m·T)] (≥ 0); default 388.33.
    """

    k1: float = 0.3774
    k2: float = 2.970
    k3: float = 388.33

    def __post_init__(self) -> None:
        positive("k1", self.k1, "A/(m·T)")
        positive("k2", self.k2, "1/T²")
        non_negative("k3", self.k3, "A/(m·T)")
        if self.k1 + self.k3 >= 1.0 / MU0:
            raise ValueError(
                f"k1 + k3 = {self.k1 + self.k3} A/(m·T): must be < 1/μ0 = {1 / MU0:.1f} "
                "(else the iron is less permeable than vacuum at B = 0)"
            )

    @cached_property
    def b_knee(self) -> float:
        """Flux density [T] where dH/dB = 1/μ0 and the curve continues linearly."""
        k1, k2, k3 = self.k1, self.k2, self.k3

        def g(b2):  # dH/dB − 1/μ0 as a function of B², increasing
            return k1 * math.exp(k2 * b2) * (1.0 + 2.0 * k2 * b2) + k3 - 1.0 / MU0

        lo, hi = 0.0, 1.0
        while g(hi) < 0.0:
            hi *= 2.0
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            if g(mid) < 0.0:
                lo = mid
            else:
                hi = mid
        return math.sqrt(0.5 * (lo + hi))

    def h(self, b):
        """Field H [A/m] at flux density ``b`` [T] (array-like)."""
        b = np.asarray(b, dtype=float)
        a = np.abs(b)
        bk = self.b_knee
        ac = np.minimum(a, bk)
        h_in = (self.k1 * np.exp(self.k2 * ac * ac) + self.k3) * ac
        return np.sign(b) * (h_in + np.maximum(a - bk, 0.0) / MU0)

    def reluctivity(self, b):
        """Differential reluctivity dH/dB [m/H] at flux density ``b`` [T]."""
        a = np.abs(np.asarray(b, dtype=float))
        ac = np.minimum(a, self.b_knee)
        r = self.k1 * np.exp(self.k2 * ac * ac) * (1.0 + 2.0 * self.k2 * ac * ac) + self.k3
        return np.where(a > self.b_knee, 1.0 / MU0, r)

    def b(self, h):
        """Flux density B [T] at field ``h`` [A/m] (the inverse of :meth:`h`, by iteration)."""
        h = np.asarray(h, dtype=float)
        _, bh, _ = self.intersect(np.zeros_like(h), h)
        return bh

    def intersect(self, a, rhs):
        """Intersection of the curve with the load line ``H + a·B = rhs``.

        ``a`` [A/(m·T)] ≥ 0 and ``rhs`` [A/m] broadcast; returns ``(H, B, dB/dH)`` [A/m, T, H/m].
        """
        a, rhs = np.broadcast_arrays(np.asarray(a, float), np.asarray(rhs, float))
        sign = np.sign(rhs)
        r = np.abs(rhs)

        def fun(x):
            return self.h(x) + a * x - r, self.reluctivity(x) + a

        # H(B) ≥ (k1 + k3)·B bounds the root by r/(k1 + k3 + a); the left side is convex in
        # B ≥ 0, so Newton from that bound approaches the root monotonically.
        hi = r / (self.k3 + self.k1 + a)
        x = _monotone_root(fun, np.zeros_like(r), hi, hi, scale=1e-300)
        return sign * self.h(x), sign * x, 1.0 / self.reluctivity(x)


# ---- the magnet ---------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class CircuitState:
    """Solution of the magnetic circuit at given current, gap and lateral offset (arrays).

    Attributes
    ----------
    flux : ndarray
        Core flux Φ [Wb] (through coil, iron and PM).
    flux_linkage : ndarray
        Coil flux linkage ψ = N Φ [Wb].
    air_mmf : ndarray
        Magnetic potential u = Φ/P_t across the air permeance (gap ∥ leakage) [A].
    gap_flux_density : ndarray
        Mean flux density in the pole gaps, u·P_g/(w l) [T].
    iron_flux_density : ndarray
        Iron flux density Φ/A_fe [T].
    iron_field : ndarray
        Iron field strength H [A/m].
    lift : ndarray
        Attraction F_z = −∂W′/∂c [N] (> 0 pulls the magnet towards the rail).
    guidance : ndarray
        Lateral force F_y = ∂W′/∂y on the magnet [N] (restoring: < 0 for y > 0).
    """

    flux: np.ndarray
    flux_linkage: np.ndarray
    air_mmf: np.ndarray
    gap_flux_density: np.ndarray
    iron_flux_density: np.ndarray
    iron_field: np.ndarray
    lift: np.ndarray
    guidance: np.ndarray


@dataclass(frozen=True, eq=False)
class OperatingPoint:
    """Exact tangent of the circuit at an operating point (arrays; all derivatives analytic).

    Attributes
    ----------
    lift : ndarray
        F_z [N].
    guidance : ndarray
        F_y [N].
    flux_linkage : ndarray
        ψ [Wb].
    k_i : ndarray
        Current gain ∂F_z/∂i [N/A] (= −∂ψ/∂c).
    k_c : ndarray
        Gap stiffness −∂F_z/∂c [N/m].
    inductance : ndarray
        Incremental inductance ∂ψ/∂i [H].
    dpsi_dc : ndarray
        ∂ψ/∂c [Wb/m] (the coil's back-EMF is ``dpsi_dc·ċ``).
    dpsi_dy : ndarray
        ∂ψ/∂y [Wb/m] (= ∂F_y/∂i).
    k_y : ndarray
        Guidance stiffness −∂F_y/∂y [N/m].
    dfz_dy : ndarray
        ∂F_z/∂y [N/m] (= −∂F_y/∂c by reciprocity).
    """

    lift: np.ndarray
    guidance: np.ndarray
    flux_linkage: np.ndarray
    k_i: np.ndarray
    k_c: np.ndarray
    inductance: np.ndarray
    dpsi_dc: np.ndarray
    dpsi_dy: np.ndarray
    k_y: np.ndarray
    dfz_dy: np.ndarray


_GL_CACHE: dict[int, tuple[np.ndarray, np.ndarray]] = {}


def _gauss_legendre(n: int) -> tuple[np.ndarray, np.ndarray]:
    if n not in _GL_CACHE:
        _GL_CACHE[n] = np.polynomial.legendre.leggauss(n)
    return _GL_CACHE[n]


@dataclass(frozen=True)
class UCoreMagnet:
    """A U-core magnet under a rail: two pole faces, a coil, saturating iron, optional PM.

    Defaults are the seed-000 class magnet of the EMS vehicle data sheet (``docs/magnetics.md``)
    with the iron cross-section equal to the pole area (:func:`ems_u_magnet` gives the
    calibrated one, :func:`empm_conveyor_magnet` the EM-PM conveyor magnet). See the module
    docstring for the circuit.

    Attributes
    ----------
    turns : float
        Coil turns N [-] (> 0); default 450.
    pole_width : float
        Pole face width w [m] (> 0), across the rail; default 0.028.
    pole_length : float
        Pole face length l [m] (> 0), along the rail; default 1.46.
    iron_length : float
        Mean iron path length l_fe [m] (> 0), core and rail together; default 0.4.
    iron_area : float or None
        Iron cross-section A_fe [m²] (> 0); default None: the pole area ``w·l``.
    leakage_ratio : float
        Leakage permeance as a fraction of the gap permeance ``μ0 w l / (2 c_n)`` at
        ``nominal_gap`` c_n, y = 0 [-] (≥ 0); default 0.2. The leakage permeance itself is
        gap-independent and in parallel with the gaps.
    nominal_gap : float
        Gap c_n [m] (> 0) at which ``leakage_ratio`` is stated; default 0.010.
    fringe_height : float
        Height h_f of the pole flanks that fringe to the rail's flanks [m] (≥ 0); default 0
        (no flank fringing, as in the data sheet's P(c, y)).
    pm_thickness : float
        Permanent-magnet thickness h_m along the flux [m] (≥ 0); default 0: no PM.
    pm_remanence : float
        PM remanence B_r [T] (≥ 0); default 1.2 (sintered NdFeB).
    pm_recoil_permeability : float
        PM relative recoil permeability μ_rec [-] (≥ 1); default 1.05.
    pm_area : float or None
        PM cross-section A_pm [m²] (> 0); default None: the pole area.
    bh : ExponentialSumBH or BrauerBH
        Iron B-H curve; default :class:`ExponentialSumBH` ().
    """

    turns: float = 450.0
    pole_width: float = 0.028
    pole_length: float = 1.46
    iron_length: float = 0.4
    iron_area: float | None = None
    leakage_ratio: float = 0.2
    nominal_gap: float = 0.010
    fringe_height: float = 0.0
    pm_thickness: float = 0.0
    pm_remanence: float = 1.2
    pm_recoil_permeability: float = 1.05
    pm_area: float | None = None
    bh: ExponentialSumBH | BrauerBH = field(default_factory=ExponentialSumBH)

    def __post_init__(self) -> None:
        positive("turns", self.turns, "")
        positive("pole_width", self.pole_width, "m")
        positive("pole_length", self.pole_length, "m")
        positive("iron_length", self.iron_length, "m")
        area = self.pole_width * self.pole_length
        for name in ("iron_area", "pm_area"):
            value = getattr(self, name)
            value = area if value is None else positive(name, value, "m²")
            object.__setattr__(self, name, value)
        non_negative("leakage_ratio", self.leakage_ratio, "")
        positive("nominal_gap", self.nominal_gap, "m")
        non_negative("fringe_height", self.fringe_height, "m")
        non_negative("pm_thickness", self.pm_thickness, "m")
        non_negative("pm_remanence", self.pm_remanence, "T")
        if finite("pm_recoil_permeability", self.pm_recoil_permeability, "") < 1.0:
            raise ValueError(
                f"pm_recoil_permeability = {self.pm_recoil_permeability}: must be >= 1"
            )
        if not isinstance(self.bh, ExponentialSumBH | BrauerBH):
            raise TypeError(f"bh = {self.bh!r}: must be an ExponentialSumBH or a BrauerBH curve")

    # ---- derived constants
    @property
    def pole_area(self) -> float:
        """Area of one pole face w·l [m²]."""
        return self.pole_width * self.pole_length

    @property
    def leakage_permeance(self) -> float:
        """Gap-independent leakage permeance P_σ [H]."""
        return self.leakage_ratio * MU0 * self.pole_area / (2.0 * self.nominal_gap)

    @property
    def pm_mmf(self) -> float:
        """PM mmf F_pm = B_r h_m/(μ0 μ_rec) [A]."""
        return self.pm_remanence * self.pm_thickness / (MU0 * self.pm_recoil_permeability)

    @property
    def pm_reluctance(self) -> float:
        """PM reluctance R_pm = h_m/(μ0 μ_rec A_pm) [1/H]."""
        return self.pm_thickness / (MU0 * self.pm_recoil_permeability * self.pm_area)

    @property
    def pm_current(self) -> float:
        """PM mmf as coil current F_pm/N [A] (the ``i_pm`` of the linear-iron EM-PM law)."""
        return self.pm_mmf / self.turns

    # ---- input checks
    def _inputs(self, current, gap, lateral):
        i = finite_array("current", current, "A")
        c = finite_array("gap", gap, "m", low=0.0, low_open=True)
        y = finite_array("lateral", lateral, "m", low=-self.pole_width, high=self.pole_width)
        return np.broadcast_arrays(i, c, y)

    # ---- permeances
    def _permeance(self, c, y, order: int = 1):
        """``P_t`` and its derivatives in (c, y) [H, H/m, H/m²]; the two gaps in series."""
        mu_l = MU0 * self.pole_length
        w = self.pole_width
        t = y / c
        at = np.arctan(t)
        s = w - (2.0 / np.pi) * y * at  # effective width of −∂P_face/∂c
        p_face = mu_l / c * (w - (2.0 / np.pi) * (y * at - 0.5 * c * np.log1p(t * t)))
        pc_face = -mu_l / (c * c) * s
        py_face = -2.0 * mu_l / (np.pi * c) * at
        h = self.fringe_height
        p_fr = 2.0 * mu_l / np.pi * np.log1p(np.pi * h / c)
        pc_fr = -2.0 * mu_l * h / (c * (c + np.pi * h))
        out = {
            "p": 0.5 * (p_face + p_fr) + self.leakage_permeance,
            "pc": 0.5 * (pc_face + pc_fr),
            "py": 0.5 * py_face,
        }
        if order >= 2:
            r2 = c * c + y * y
            pcc_face = 2.0 * mu_l / c**3 * s - mu_l / (c * c) * (2.0 * y * y / (np.pi * r2))
            pcy_face = 2.0 * mu_l / (np.pi * c * c) * (at + y * c / r2)
            pyy_face = -2.0 * mu_l / (np.pi * r2)
            pcc_fr = 2.0 * mu_l * h * (2.0 * c + np.pi * h) / (c * c * (c + np.pi * h) ** 2)
            out.update(pcc=0.5 * (pcc_face + pcc_fr), pcy=0.5 * pcy_face, pyy=0.5 * pyy_face)
        return out

    def _solve(self, i, c, y, order: int = 1):
        perm = self._permeance(c, y, order)
        p_t = perm["p"]
        r_lin = 1.0 / p_t + self.pm_reluctance
        m = self.turns * i + self.pm_mmf
        a = self.iron_area * r_lin / self.iron_length
        h, b, mu_d = self.bh.intersect(a, m / self.iron_length)
        phi = b * self.iron_area
        u = phi / p_t
        return perm, phi, u, h, b, mu_d, r_lin

    def solve(self, current, gap, lateral=0.0) -> CircuitState:
        """Solve the circuit at ``current`` [A], ``gap`` c [m] (> 0) and ``lateral`` offset
        y [m] (|y| ≤ w), broadcast together; returns a :class:`CircuitState`."""
        i, c, y = self._inputs(current, gap, lateral)
        perm, phi, u, h, b, _, _ = self._solve(i, c, y)
        p_g = perm["p"] - self.leakage_permeance
        return CircuitState(
            flux=phi,
            flux_linkage=self.turns * phi,
            air_mmf=u,
            gap_flux_density=u * p_g / self.pole_area,
            iron_flux_density=b,
            iron_field=h,
            lift=-0.5 * u * u * perm["pc"],
            guidance=0.5 * u * u * perm["py"],
        )

    def flux_linkage(self, current, gap, lateral=0.0):
        """Coil flux linkage ψ [Wb] at ``current`` [A], ``gap`` [m], ``lateral`` [m]."""
        return self.solve(current, gap, lateral).flux_linkage

    def forces(self, current, gap, lateral=0.0):
        """``(lift, guidance)`` [N] at ``current`` [A], ``gap`` [m], ``lateral`` [m]."""
        s = self.solve(current, gap, lateral)
        return s.lift, s.guidance

    def coenergy(self, current, gap, lateral=0.0, *, nodes: int = 64):
        """Co-energy W′ = ∫ ψ di′ [J] from the zero-flux current −F_pm/N to ``current`` [A].

        Gauss–Legendre quadrature with ``nodes`` points (default 64, ≥ 2) over the current,
        at ``gap`` [m] and ``lateral`` [m]. The integrand ψ(i′) is smooth; against the exact
        Legendre transform the default's error is ≤ 1e-10 relative over seed 000's range
        (deep saturation converges slowest: 4e-7 with 32 nodes at 55 A, 6 mm).
        """
        n = count("nodes", nodes, 2)
        i, c, y = self._inputs(current, gap, lateral)
        x, wq = _gauss_legendre(n)
        i0 = -self.pm_current
        half = 0.5 * (i - i0)
        nodes_i = i0 + half[..., None] * (1.0 + x)
        _, phi, *_ = self._solve(nodes_i, c[..., None], y[..., None])
        return half * np.sum(wq * self.turns * phi, axis=-1)

    def linearise(self, current, gap, lateral=0.0) -> OperatingPoint:
        """Exact tangent (:class:`OperatingPoint`) at ``current`` [A], ``gap`` [m], ``lateral``
        [m]: the second derivatives of the co-energy, in closed form."""
        i, c, y = self._inputs(current, gap, lateral)
        perm, phi, u, _, _, mu_d, r_lin = self._solve(i, c, y, order=2)
        p_t, pc, py = perm["p"], perm["pc"], perm["py"]
        n = self.turns
        # dΦ/dM at constant (c, y): series of the linear reluctances and the iron's tangent.
        d = 1.0 / (r_lin + self.iron_length / (self.iron_area * mu_d))
        dphi_dc = phi * pc / p_t**2 * d  # ∂Φ/∂c at constant M
        dphi_dy = phi * py / p_t**2 * d
        du_dm = d / p_t
        du_dc = dphi_dc / p_t - phi * pc / p_t**2
        du_dy = dphi_dy / p_t - phi * py / p_t**2
        return OperatingPoint(
            lift=-0.5 * u * u * pc,
            guidance=0.5 * u * u * py,
            flux_linkage=n * phi,
            k_i=-u * pc * n * du_dm,
            k_c=u * du_dc * pc + 0.5 * u * u * perm["pcc"],
            inductance=n * n * d,
            dpsi_dc=n * dphi_dc,
            dpsi_dy=n * dphi_dy,
            k_y=-(u * du_dy * py + 0.5 * u * u * perm["pyy"]),
            dfz_dy=-(u * du_dy * pc + 0.5 * u * u * perm["pcy"]),
        )

    def unsaturated_lift(self, current, gap):
        """Closed form μ0 N² w l i²/(4c²) [N] at y = 0: no iron reluctance, PM, or fringe."""
        i = finite_array("current", current, "A")
        c = finite_array("gap", gap, "m", low=0.0, low_open=True)
        return MU0 * self.turns**2 * self.pole_area * i * i / (4.0 * c * c)

    def describe(self) -> str:
        """Every parameter as ``name=value`` (with the B-H curve), for provenance strings."""
        parts = [f"{f.name}={getattr(self, f.name)!r}" for f in fields(self)]
        return f"UCoreMagnet({', '.join(parts)})"


# ---- the calibrated magnets ---------------------------------------------------------------------
EMS_IRON_AREA_RATIO = 0.957
"""Iron cross-section of :func:`ems_u_magnet` as a multiple of its pole area [-] (calibrated)."""

EMPM_PM_REMANENCE = 1.2286
"""PM remanence [T] of :func:`empm_conveyor_magnet` (calibrated)."""


def ems_u_magnet(**overrides) -> UCoreMagnet:
    """The seed-000 class magnet of the EMS vehicle data sheet, calibrated to seed 000's saturation.

    N = 450, w = 28 mm, l = 1.46 m, l_fe = 0.4 m, leakage 20 % of the gap permeance at the
    10 mm nominal gap, default B-H curve, no flank fringing, no PM. The iron cross-section is
    the one assumed parameter adjusted to meet F(55 A, 10 mm) = 60 kN (seed 000's measured
    saturation): ``A_fe = EMS_IRON_AREA_RATIO·w·l``. ``overrides`` replace any field (the iron
    area follows overridden pole dimensions unless it is given itself).
    """
    base = {
        "turns": 450.0,
        "pole_width": 0.028,
        "pole_length": 1.46,
        "iron_length": 0.4,
        "leakage_ratio": 0.2,
        "nominal_gap": 0.010,
    }
    base.update(overrides)
    if "iron_area" not in overrides:
        base["iron_area"] = EMS_IRON_AREA_RATIO * base["pole_width"] * base["pole_length"]
    return UCoreMagnet(**base)


def empm_conveyor_magnet(**overrides) -> UCoreMagnet:
    """The EM-PM hybrid magnet of the reference conveyor (seeds 001/002, ``docs/model.md``).

    U-core with two 150 × 20 mm poles, 500 turns, a 5 mm NdFeB magnet (μ_rec = 1.05) in the
    core, iron path 0.25 m with the pole area as cross-section, no leakage, no fringing. With
    linear iron this circuit is exactly ``F = K (i + i_pm)²/(c + c_pm)²`` with
    ``K = μ0 N² w l/4``, ``i_pm = F_pm/N`` and ``c_pm = h_m/(2 μ_rec) + l_fe/(2 μ_r)``; the
    remanence ``EMPM_PM_REMANENCE`` is calibrated so that four magnets carry the seeds'
    285.4 kgf at 0 A, 3 mm. ``overrides`` replace any field.
    """
    base = {
        "turns": 500.0,
        "pole_width": 0.020,
        "pole_length": 0.150,
        "iron_length": 0.25,
        "leakage_ratio": 0.0,
        "nominal_gap": 0.003,
        "pm_thickness": 0.005,
        "pm_remanence": EMPM_PM_REMANENCE,
        "pm_recoil_permeability": 1.05,
    }
    base.update(overrides)
    return UCoreMagnet(**base)


# ---- tables -------------------------------------------------------------------------------------
def _axis(name: str, values, unit: str, **bounds) -> np.ndarray:
    a = finite_array(name, values, unit, **bounds)
    if a.ndim != 1 or a.size < 2:
        raise ValueError(f"{name}: must be a 1-D array of at least 2 values [{unit}]")
    if np.any(np.diff(a) <= 0.0):
        raise ValueError(f"{name}: must be strictly increasing [{unit}]")
    return a


def _fmt_axis(a: np.ndarray, unit: str, scale: float = 1.0) -> str:
    v = a / scale
    return f"{v[0]:g}..{v[-1]:g} {unit} ({a.size} knots)"


def generate_table(magnet: UCoreMagnet, *, current, gap, lateral=None) -> dict:
    """A force table of ``magnet`` on a grid, as a measurement would give it.

    Parameters
    ----------
    magnet : UCoreMagnet
        The magnet.
    current : array-like
        Current knots [A], strictly increasing (≥ 2 values).
    gap : array-like
        Gap knots [m], strictly increasing, > 0.
    lateral : array-like or None
        Lateral-offset knots [m], strictly increasing, |y| ≤ pole width; default None: no
        lateral axis (y = 0).

    Returns
    -------
    dict
        ``current`` (n_i,) [A], ``gap`` (n_c,) [m], ``lateral`` (n_y,) [m] or None, ``lift``
        (n_i, n_c[, n_y]) [N], ``guidance`` (same shape) [N] or None, ``flux_linkage`` (same
        shape) [Wb], ``provenance`` (str): what generated the table, with every parameter.
    """
    if not isinstance(magnet, UCoreMagnet):
        raise TypeError(f"magnet = {magnet!r}: must be a UCoreMagnet")
    i = _axis("current", current, "A")
    c = _axis("gap", gap, "m", low=0.0, low_open=True)
    if lateral is None:
        s = magnet.solve(i[:, None], c[None, :], 0.0)
        y = None
    else:
        y = _axis("lateral", lateral, "m", low=-magnet.pole_width, high=magnet.pole_width)
        s = magnet.solve(i[:, None, None], c[None, :, None], y[None, None, :])
    grid = f"current {_fmt_axis(i, 'A')}, gap {_fmt_axis(c, 'mm', 1e-3)}"
    if y is not None:
        grid += f", lateral {_fmt_axis(y, 'mm', 1e-3)}"
    provenance = (
        "generated by maglev.magnetics.generate_table: saturating magnetic circuit "
        "N·i + F_pm = Φ·(R_pm + 1/P_t(c, y)) + l_fe·H(Φ/A_fe), lift = −∂W′/∂c and guidance = "
        f"∂W′/∂y of one co-energy (SI units); grid: {grid}; magnet: {magnet.describe()}"
    )
    return {
        "current": i,
        "gap": c,
        "lateral": y,
        "lift": s.lift,
        "guidance": None if y is None else s.guidance,
        "flux_linkage": s.flux_linkage,
        "provenance": provenance,
    }


def _shipped(name: str):
    names = tuple(_SHIPPED)
    if not isinstance(name, str) or name not in _SHIPPED:
        raise ValueError(f"name = {name!r}: must be one of {', '.join(map(repr, names))}")
    return _SHIPPED[name]


_SHIPPED = {
    # seed 000's measured range: current 0–55 A, gap 6–14 mm, lateral 0–15 mm
    "ems_u_magnet": (
        ems_u_magnet,
        {
            "current": (0.0, 55.0, 23),  # 2.5 A
            "gap": (6e-3, 14e-3, 17),  # 0.5 mm
            "lateral": (0.0, 15e-3, 13),  # 1.25 mm
        },
    ),
    # the conveyor's command range ±10 A, from nearly stuck to beyond the landing stops
    "empm_conveyor": (
        empm_conveyor_magnet,
        {
            "current": (-10.0, 10.0, 41),  # 0.5 A
            "gap": (0.5e-3, 8e-3, 31),  # 0.25 mm
        },
    ),
}


def shipped_table(name: str) -> dict:
    """Generate afresh the table shipped as ``maglev/data/<name>.npz`` (same magnet, same grid).

    ``name`` is ``"ems_u_magnet"`` (:func:`ems_u_magnet` on seed 000's grid: current 0–55 A in
    2.5 A, gap 6–14 mm in 0.5 mm, lateral offset 0–15 mm in 1.25 mm) or ``"empm_conveyor"``
    (:func:`empm_conveyor_magnet`: current −10…10 A in 0.5 A, gap 0.5–8 mm in 0.25 mm, no
    lateral axis). Returns what :func:`generate_table` returns.
    """
    factory, grid = _shipped(name)
    axes = {k: np.linspace(*v) for k, v in grid.items()}
    return generate_table(factory(), **axes)


def save_table(path, table: dict) -> None:
    """Write ``table`` (as :func:`generate_table` returns it) to the ``.npz`` file ``path``.

    Keys ``current``, ``gap``, ``lateral`` (omitted if None), ``lift``, ``guidance`` (omitted
    if None), ``flux_linkage`` and ``provenance`` (a 0-d string array). The archive has fixed
    member times, so the same table gives the same bytes.
    """
    import zipfile

    keys = ("current", "gap", "lateral", "lift", "guidance", "flux_linkage", "provenance")
    missing = [k for k in keys if k not in table]
    if missing:
        raise ValueError(f"table: missing keys {missing}")
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        for key in keys:
            value = table[key]
            if value is None:
                continue
            arr = np.array(str(value)) if key == "provenance" else np.asarray(value, float)
            info = zipfile.ZipInfo(f"{key}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            with zf.open(info, "w") as fh:
                np.lib.format.write_array(fh, arr, allow_pickle=False)


def load_table(name: str) -> dict:
    """A force table shipped with maglev: ``"ems_u_magnet"`` or ``"empm_conveyor"``.

    Returns the same keys as :func:`generate_table` (``lateral`` and ``guidance`` are None
    for a table without a lateral axis); units as there. :func:`shipped_table` regenerates it.
    """
    from importlib.resources import files

    _shipped(name)
    with (files("maglev") / "data" / f"{name}.npz").open("rb") as fh:
        with np.load(fh, allow_pickle=False) as z:
            out = {k: z[k] for k in z.files}
    out["provenance"] = str(out["provenance"])
    out.setdefault("lateral", None)
    out.setdefault("guidance", None)
    return out
