"""Guideway irregularity: profiles, PSD forms, random synthesis, chord versine and its bound.

Everything here is design-time Python (NumPy/SciPy); the Rust core only reads the sampled
profile ``z(s)`` along the track coordinate ``s``.

Units and conventions (see ``docs/guideway.md``):

- ``s`` track coordinate [m]; ``z`` deviation of the rail face from its design line [m]
  (vertical elevation or lateral alignment — the same maths applies to both).
- Wavenumber ``Ω`` is the *angular* spatial frequency [rad/m], ``Ω = 2π/λ`` for a wavelength
  ``λ`` [m]. A PSD ``S(Ω)`` is one-sided over ``Ω > 0`` in [m²/(rad/m)], so that the variance
  of ``z`` in a band is ``σ² = ∫ S(Ω) dΩ``. A PSD ``G(f)`` in cycles per metre converts as
  ``S(Ω) = G(Ω/2π)/(2π)`` (:class:`CyclesPsd`, :meth:`TabulatedPsd.from_cycles`).
- Synthesis (:func:`synthesise`) is the sum of cosines with random phases

      z(s) = Σ_k √(2 S(Ω_k) ΔΩ) cos(Ω_k (s − s₀) + φ_k),   φ_k ~ U[0, 2π),

  from an explicit seed: the same seed gives the same profile bit for bit.
- Chord versine (:func:`versine`) ``v(x) = z(x) − ½[z(x − C/2) + z(x + C/2)]``, positive where
  the rail lies above the chord through its two ends. A sine of wavelength ``λ`` has the gain
  ``1 − cos(πC/λ)`` (:func:`versine_gain`).
- :func:`limit_versine` bounds ``|v|`` by scaling the whole profile (the default; it keeps the
  PSD's shape and changes only its level) or by rejecting seeds.
"""

from __future__ import annotations

import math
import numbers
import os
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import scipy.fft
import scipy.integrate

from maglev._maglev import InvalidParameterError
from maglev._validate import bounded, choice, finite, finite_array, flag, refuse, show

__all__ = [
    "DEFAULT_A",
    "DEFAULT_BAND",
    "DEFAULT_CHORD",
    "DEFAULT_SPACING",
    "DEFAULT_VERSINE_BOUND",
    "CornerPsd",
    "CyclesPsd",
    "GermanPsd",
    "PowerLawPsd",
    "Profile",
    "RailPsd",
    "TabulatedPsd",
    "VersineLimit",
    "band_variance",
    "limit_versine",
    "synthesise",
    "versine",
    "versine_gain",
    "versine_variance",
]

# --------------------------------------------------------------------------------------------
# defaults for a conveyor guiderail (seeds 001/002; reasoning in docs/guideway.md)
# --------------------------------------------------------------------------------------------
#: Wavenumber band [rad/m]: wavelengths 10 m … 0.1 m. Longer waves are alignment (surveyed
#: and shimmed), shorter ones are below the 150 mm pole face, which averages them out.
DEFAULT_BAND: tuple[float, float] = (2.0 * math.pi / 10.0, 2.0 * math.pi / 0.1)
#: Level A [m·rad] of every PSD form: σ ≈ 0.25–0.28 mm over DEFAULT_BAND (sub-mm rail).
DEFAULT_A: float = 5.0e-8
#: Sample spacing [m]: 10 samples on the shortest default wavelength (0.1 m).
DEFAULT_SPACING: float = 0.01
#: Chord [m]: 1.0 m, the front-to-rear magnet pitch of the reference conveyor.
DEFAULT_CHORD: float = 1.0
#: Allowable versine [m]: ±2 mm (seed 001, section 2.C).
DEFAULT_VERSINE_BOUND: float = 2.0e-3

#: Corner wavenumbers of the German high-speed spectra [rad/m] scaled ×10 in wavenumber
#: (rail track 1–100 m → conveyor 0.1–10 m): Ω_c = 8.246 (λ ≈ 0.76 m), Ω_r = 0.206 (λ ≈ 30 m).
_OMEGA_C_RAIL = 8.246
_OMEGA_R_RAIL = 0.206
#: Corner of CornerPsd [rad/m]: λ_c = 10 m, the longest default wavelength.
_OMEGA_C_CORNER = 2.0 * math.pi / 10.0

_TWO_PI = 2.0 * math.pi
_UNITS = {"m": 1.0, "mm": 1.0e-3}
#: Largest (components × points) block evaluated at once by the cosine sum (≈ 32 MB).
_BLOCK = 4_000_000
#: Most samples of a synthesised or resampled profile (80 MB of z).
MAX_PROFILE_POINTS = 10_000_000
#: Most cosines of a synthesis.
MAX_COMPONENTS = 10_000_000
#: Largest components × points of a "cosines" synthesis (about a minute; "ifft" is cheaper).
MAX_COSINE_WORK = 10_000_000_000
#: Corner wavenumbers Ω_c, Ω_r of CornerPsd, RailPsd and GermanPsd lie within [1e-6, 1e6]
#: rad/m (wavelengths from about 6 µm to 6000 km), so that Ω_c², Ω_r² neither overflow nor
#: vanish (RailPsd's Ω_r may also be 0).
MIN_CORNER = 1.0e-6
MAX_CORNER = 1.0e6
#: Largest level A [m·rad] of CornerPsd, RailPsd and GermanPsd: σ ≈ 1 m over the default
#: band, far beyond any guideway (the defaults are 5e-8).
MAX_LEVEL = 1.0
#: Largest |start| [m] of a synthesised profile (the grid start + k·spacing must resolve the
#: spacing; an alignment is at most 1e5 m long).
MAX_START = 1.0e9
#: Longest chord [m] of :func:`versine_variance` (a magnet pitch or survey chord is 0.1-30 m).
MAX_CHORD = 1.0e3
#: Largest band omega_max [rad/m] of :func:`versine_variance` (a wavelength of about 6 µm).
MAX_VERSINE_WAVENUMBER = 1.0e6
#: Largest versine bound [m] of :func:`limit_versine` (the default is 2e-3).
MAX_VERSINE_BOUND = 1.0
#: Periods 4π/C of the versine weight integrated directly by :func:`versine_variance`.
_DIRECT_PERIODS = 8


# --------------------------------------------------------------------------------------------
# validation helpers
# --------------------------------------------------------------------------------------------
def _real(name: str, value, unit: str) -> float:
    return finite(name, value, unit)


def _positive(name: str, value, unit: str) -> float:
    v = _real(name, value, unit)
    if not v > 0.0:
        raise InvalidParameterError(f"{name} = {v}: must be finite and > 0 [{unit}]")
    return v


def _non_negative(name: str, value, unit: str) -> float:
    v = _real(name, value, unit)
    if not v >= 0.0:
        raise InvalidParameterError(f"{name} = {v}: must be finite and >= 0 [{unit}]")
    return v


def _level(psd) -> None:
    """Validates and stores ``A`` [m·rad] of a corner form: finite, > 0 and <= MAX_LEVEL."""
    object.__setattr__(psd, "A", bounded("A", psd.A, "m·rad", 0.0, MAX_LEVEL, low_open=True))


def _corner(name: str, value) -> float:
    """A corner wavenumber [rad/m] within [MIN_CORNER, MAX_CORNER]."""
    return bounded(name, value, "rad/m", MIN_CORNER, MAX_CORNER)


def _check_two_corners(psd, *, lower_may_be_zero: bool) -> None:
    """Validates and stores ``A`` [m·rad] and the corners ``omega_r < omega_c`` [rad/m] of a
    two-corner PSD: both within [MIN_CORNER, MAX_CORNER] (``omega_r`` may also be 0 if
    ``lower_may_be_zero``)."""
    _level(psd)
    c = _corner("omega_c", psd.omega_c)
    if lower_may_be_zero:
        r = _real("omega_r", psd.omega_r, "rad/m")
        if r != 0.0:
            if not MIN_CORNER <= r <= MAX_CORNER:
                raise refuse(
                    "omega_r",
                    r,
                    f"0 or finite and >= {MIN_CORNER:g} rad/m and <= {MAX_CORNER:g} rad/m",
                )
        bound = "0 <="
    else:
        r, bound = _corner("omega_r", psd.omega_r), "0 <"
    if not r < c:
        raise InvalidParameterError(
            f"omega_r = {r!r}: must satisfy {bound} omega_r < omega_c = {c!r} [rad/m]"
        )
    object.__setattr__(psd, "omega_c", c)
    object.__setattr__(psd, "omega_r", 0.0 if r == 0.0 else r)


def _psd(psd):
    """``psd`` if it is callable (a PSD S(Ω)), else InvalidParameterError naming it."""
    if not callable(psd):
        raise refuse("psd", psd, "a callable S(Ω) [m²/(rad/m)] of the wavenumber Ω [rad/m]")
    return psd


def _has_bool(value) -> bool:
    """Whether a (nested) list or tuple holds a bool, which NumPy would turn into 0.0/1.0."""
    if isinstance(value, bool | np.bool_):
        return True
    return isinstance(value, list | tuple) and any(_has_bool(x) for x in value)


def _real_array(name: str, value, unit: str, *, positive: bool = False) -> np.ndarray:
    """``value`` as a 1-D float array of finite real numbers (> 0 if ``positive``), else
    InvalidParameterError naming ``name`` (ragged, complex, string or bool entries too)."""
    try:
        raw = np.asarray(value) if not isinstance(value, str | bytes) else np.asarray([value])
    except (TypeError, ValueError):  # a ragged nested list
        raise refuse(name, value, "a 1-D array of real numbers", unit) from None
    if (
        _has_bool(value)
        or raw.dtype.kind in "cUSbV"
        or (
            raw.dtype.kind == "O"
            and any(isinstance(x, str | bytes | bool | np.bool_ | complex) for x in raw.flat)
        )
    ):
        raise refuse(name, value, "a 1-D array of real numbers", unit, wrong_type=True)
    a = finite_array(name, raw, unit, low=0.0 if positive else None, low_open=True)
    if a.ndim != 1:
        raise refuse(name, value, f"a 1-D array [{unit}], got shape {a.shape}")
    return a


def _integer(name: str, value, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < minimum:
        raise InvalidParameterError(f"{name} = {value!r}: must be an integer >= {minimum}")
    return int(value)


def _band(band) -> tuple[float, float]:
    """``band`` as (omega_min, omega_max) [rad/m] with 0 < omega_min < omega_max, or raise."""
    try:
        lo, hi = band
    except (TypeError, ValueError) as exc:
        raise InvalidParameterError(
            f"band = {band!r}: must be a pair (omega_min, omega_max) [rad/m]"
        ) from exc
    lo = _positive("band omega_min", lo, "rad/m")
    hi = _positive("band omega_max", hi, "rad/m")
    if not lo < hi:
        raise InvalidParameterError(
            f"band = ({lo}, {hi}): must satisfy 0 < omega_min < omega_max [rad/m]"
        )
    return lo, hi


def _unit(name: str, unit) -> float:
    if unit not in _UNITS:
        raise InvalidParameterError(f"{name} = {unit!r}: must be one of {sorted(_UNITS)}")
    return _UNITS[unit]


def _wavenumber(value, allow_zero: bool) -> tuple[np.ndarray, bool]:
    """``value`` as a float array of wavenumbers [rad/m] and whether it was a scalar."""
    try:
        w = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidParameterError(
            f"wavenumber = {value!r}: must be real numbers [rad/m]"
        ) from exc
    ok = np.isfinite(w) & ((w >= 0.0) if allow_zero else (w > 0.0))
    if not np.all(ok):
        bound = ">= 0" if allow_zero else "> 0"
        bad = w[~ok].ravel()[0]
        raise InvalidParameterError(
            f"wavenumber = {bad}: must be finite and {bound} [rad/m] for this PSD"
        )
    return w, w.ndim == 0


def _out(value: np.ndarray, scalar: bool):
    return float(value) if scalar else value


def _finite_variance(lo: float, compute) -> float:
    """``compute()`` (a band variance [m²]) if finite, else InvalidParameterError naming the
    band's lower edge (the forms that diverge as Ω → 0 overflow there)."""
    try:
        v = float(compute())
    except (OverflowError, ZeroDivisionError):
        v = math.inf
    if not math.isfinite(v):
        raise InvalidParameterError(
            f"band omega_min = {lo!r}: must be large enough for a finite variance (this PSD "
            "diverges as Ω → 0) [rad/m]"
        )
    return v


def _finite_psd(w: np.ndarray, compute) -> np.ndarray:
    """``compute()`` (the PSD at wavenumbers ``w``) if finite everywhere, else
    InvalidParameterError naming the first wavenumber where it overflows: the forms that
    diverge as Ω → 0 have no finite value below about 1e-77 rad/m."""
    with np.errstate(all="ignore"):
        s = np.asarray(compute(), dtype=float)
    bad = ~np.isfinite(s)
    if np.any(bad):
        where = float(np.asarray(w, dtype=float)[np.broadcast_to(bad, np.shape(w))].ravel()[0])
        raise InvalidParameterError(
            f"wavenumber = {where!r}: must be large enough for a finite S(Ω) (this PSD "
            "diverges as Ω → 0) [rad/m]"
        )
    return s


def _rng(seed) -> np.random.Generator:
    """A Generator from an explicit seed: int >= 0, SeedSequence or Generator (used as is)."""
    if isinstance(seed, np.random.Generator):
        return seed
    if isinstance(seed, np.random.SeedSequence):
        return np.random.default_rng(seed)
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise InvalidParameterError(
            f"seed = {seed!r}: must be an explicit int >= 0, a numpy SeedSequence or Generator"
        )
    return np.random.default_rng(int(seed))


# --------------------------------------------------------------------------------------------
# Profile
# --------------------------------------------------------------------------------------------
def _frozen_array(name: str, value) -> np.ndarray:
    try:
        raw = np.asarray(value) if not isinstance(value, str) else np.asarray([value])
    except (TypeError, ValueError):  # a ragged nested list
        raw = np.asarray([None])
    if raw.dtype.kind in "USbc":
        raise refuse(name, value, "real numbers (not strings or bools)", "m", wrong_type=True)
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidParameterError(f"{name} must be a 1-D array of real numbers [m]") from exc
    if arr.ndim != 1:
        raise InvalidParameterError(f"{name} must be a 1-D array [m], got shape {arr.shape}")
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        raise InvalidParameterError(
            f"{name}[{bad[0]}] = {arr[bad[0]]}: all values must be finite [m]"
        )
    arr.flags.writeable = False
    return arr


@dataclass(frozen=True, eq=False)
class Profile:
    """A rail-face deviation sampled along the track.

    Attributes
    ----------
    s : (n,) float array
        Track coordinate [m], strictly increasing, n ≥ 4. Need not be uniform (a measured
        profile), though :func:`synthesise` produces a uniform grid.
    z : (n,) float array
        Deviation from the design line at ``s`` [m]: elevation (+ up) for a vertical profile,
        lateral offset (+ left) for an alignment profile.

    Both arrays are copied and made read-only.
    """

    s: np.ndarray
    z: np.ndarray
    _uniform: bool = field(init=False, repr=False)

    def __post_init__(self) -> None:
        s = _frozen_array("s", self.s)
        z = _frozen_array("z", self.z)
        if s.size < 4:
            raise InvalidParameterError(f"s has {s.size} points: a profile needs at least 4")
        if z.shape != s.shape:
            raise InvalidParameterError(
                f"z has {z.size} points but s has {s.size}: they must be the same length"
            )
        ds = np.diff(s)
        bad = np.flatnonzero(~(ds > 0.0))
        if bad.size:
            i = int(bad[0])
            raise InvalidParameterError(
                f"s must be strictly increasing [m]: s[{i + 1}] = {s[i + 1]} <= s[{i}] = {s[i]}"
            )
        mean = (s[-1] - s[0]) / (s.size - 1)
        object.__setattr__(self, "s", s)
        object.__setattr__(self, "z", z)
        object.__setattr__(self, "_uniform", bool(np.all(np.abs(ds - mean) <= 1e-9 * mean)))

    def __len__(self) -> int:
        return int(self.s.size)

    def __repr__(self) -> str:
        rms = float(np.sqrt(np.mean((self.z - self.z.mean()) ** 2)))
        return (
            f"Profile(n={len(self)}, s=[{self.s[0]:g}, {self.s[-1]:g}] m, "
            f"spacing={self.spacing:g} m, rms={rms:.3g} m)"
        )

    @property
    def length(self) -> float:
        """Covered track length ``s[-1] − s[0]`` [m]."""
        return float(self.s[-1] - self.s[0])

    @property
    def spacing(self) -> float:
        """Mean sample spacing ``length / (n − 1)`` [m]; the spacing itself when uniform."""
        return self.length / (len(self) - 1)

    @property
    def is_uniform(self) -> bool:
        """Whether the samples are equally spaced (to a relative 1e-9)."""
        return self._uniform

    def at(self, s):
        """Deviation at track coordinate(s) ``s`` [m] by linear interpolation (quick looks).

        ``s`` must lie in ``[s[0], s[-1]]``; returns a float for a scalar, else an array [m].
        """
        x = np.asarray(s, dtype=float)
        if not np.all(np.isfinite(x)) or np.any(x < self.s[0]) or np.any(x > self.s[-1]):
            raise InvalidParameterError(
                f"s must be finite and within [{self.s[0]}, {self.s[-1]}] m (the profile)"
            )
        z = np.interp(x, self.s, self.z)
        return float(z) if x.ndim == 0 else z

    def scaled(self, factor: float) -> Profile:
        """The same profile with ``z`` multiplied by ``factor`` (dimensionless, finite)."""
        return Profile(self.s, self.z * _real("factor", factor, "-"))

    def resampled(self, spacing: float) -> Profile:
        """The profile on a uniform grid ``s[0] + k·spacing`` (up to ``s[-1]``) by linear
        interpolation, e.g. a measured profile before :meth:`spec`; ``spacing`` [m] > 0."""
        spacing = _positive("spacing", spacing, "m")
        if self.length / spacing >= MAX_PROFILE_POINTS:
            raise InvalidParameterError(
                f"spacing = {spacing:g} m: the resampled profile would have "
                f"{self.length / spacing:.3g} points; must be < {MAX_PROFILE_POINTS:g}"
            )
        n = math.floor(self.length / spacing * (1.0 + 1e-12)) + 1
        if n < 4:
            raise InvalidParameterError(
                f"spacing = {spacing}: must be <= length/3 = {self.length / 3} m (>= 4 points)"
            )
        s = self.s[0] + spacing * np.arange(n)
        return Profile(s, np.interp(np.minimum(s, self.s[-1]), self.s, self.z))

    def spec(self) -> dict:
        """The rail's ``vertical_profile`` spec for the core: ``{"s0", "spacing", "values"}``
        [m]; the profile must be uniform (see :meth:`resampled`)."""
        if not self.is_uniform:
            raise InvalidParameterError(
                "profile s must be uniformly spaced for the core; use profile.resampled(spacing)"
            )
        return {"s0": float(self.s[0]), "spacing": self.spacing, "values": self.z.tolist()}

    @classmethod
    def from_csv(
        cls,
        path: str | os.PathLike,
        s_column: str = "s",
        z_column: str = "z",
        unit: str = "m",
        s_unit: str = "m",
    ) -> Profile:
        """Read a measured profile from a CSV file with a header row.

        Parameters
        ----------
        path : str or path-like
            The file; lines starting with ``#`` are comments.
        s_column, z_column : str
            Header names of the track-coordinate and deviation columns; default "s", "z".
        unit : "m" or "mm"
            Unit of the deviation column; default "m".
        s_unit : "m" or "mm"
            Unit of the track-coordinate column; default "m".
        """
        z_scale = _unit("unit", unit)
        s_scale = _unit("s_unit", s_unit)
        import pandas as pd  # here, not at the top: slow to import

        table = pd.read_csv(path, comment="#")
        missing = [c for c in (s_column, z_column) if c not in table.columns]
        if missing:
            raise InvalidParameterError(
                f"column {missing[0]!r} not in {os.fspath(path)!r}: "
                f"it has {list(table.columns)} (set s_column / z_column)"
            )
        columns = {}
        for name, col in (("s_column", s_column), ("z_column", z_column)):
            values = pd.to_numeric(table[col], errors="coerce").to_numpy(dtype=float)
            if np.isnan(values).any():
                raise InvalidParameterError(
                    f"{name} {col!r} in {os.fspath(path)!r} has missing or non-numeric entries"
                )
            columns[name] = values
        s = columns["s_column"] if s_scale == 1.0 else columns["s_column"] * s_scale
        z = columns["z_column"] if z_scale == 1.0 else columns["z_column"] * z_scale
        return cls(s, z)

    def to_csv(
        self, path: str | os.PathLike, unit: str = "m", s_column: str = "s", z_column: str = "z"
    ) -> None:
        """Write columns ``s`` [m] and ``z`` (in ``unit``, "m" or "mm"; default "m") with a
        header row, at full precision (a round trip through :meth:`from_csv` is exact in m)."""
        scale = _unit("unit", unit)
        z = self.z if scale == 1.0 else self.z / scale
        import pandas as pd  # here, not at the top: slow to import

        pd.DataFrame({s_column: self.s, z_column: z}).to_csv(
            path, index=False, float_format="%.17g"
        )


def _as_profile(profile) -> Profile:
    if not isinstance(profile, Profile):
        raise InvalidParameterError(f"profile = {profile!r}: must be a maglev Profile")
    return profile


# --------------------------------------------------------------------------------------------
# PSD forms: S(Ω) [m²/(rad/m)] over the angular wavenumber Ω [rad/m], one-sided
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class PowerLawPsd:
    """Power law ``S(Ω) = A / Ωⁿ`` [m²/(rad/m)].

    With n = 2 this is the classic guideway/rail roughness (a random walk of the slope's
    integral: equal mean-square slope per octave); it diverges at Ω → 0, so a band with
    omega_min > 0 is essential.

    Attributes
    ----------
    A : float
        Level [m²·(rad/m)ⁿ⁻¹], i.e. [m·rad] for n = 2; default DEFAULT_A = 5e-8 m·rad
        (σ ≈ 0.28 mm over the default band 0.1–10 m).
    n : float
        Exponent (dimensionless, > 0); default 2.
    """

    A: float = DEFAULT_A
    n: float = 2.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "A", _positive("A", self.A, "m²·(rad/m)^(n-1)"))
        object.__setattr__(self, "n", _positive("n", self.n, "-"))

    @classmethod
    def from_cycles(cls, A_f: float, n: float = 2.0) -> PowerLawPsd:
        """From ``G(f) = A_f / fⁿ`` in cycles per metre (``G`` [m²/(cycle/m)], ``A_f``
        [m²·(cycle/m)ⁿ⁻¹]): ``S(Ω) = G(Ω/2π)/(2π)`` gives ``A = A_f (2π)ⁿ⁻¹``."""
        n = _positive("n", n, "-")
        return cls(_positive("A_f", A_f, "m²·(cycle/m)^(n-1)") * _TWO_PI ** (n - 1.0), n)

    def __call__(self, wavenumber):
        """``S`` [m²/(rad/m)] at ``wavenumber`` Ω [rad/m] (> 0; scalar or array)."""
        w, scalar = _wavenumber(wavenumber, allow_zero=False)
        return _out(_finite_psd(w, lambda: self.A / w**self.n), scalar)

    def variance(self, band=DEFAULT_BAND) -> float:
        """``∫ S dΩ`` over ``band`` [m²]: ``A (Ω₁¹⁻ⁿ − Ω₂¹⁻ⁿ)/(n − 1)``; ``A ln(Ω₂/Ω₁)`` at
        n = 1."""
        lo, hi = _band(band)
        if self.n == 1.0:
            return self.A * math.log(hi / lo)
        return _finite_variance(
            lo, lambda: self.A * (lo ** (1.0 - self.n) - hi ** (1.0 - self.n)) / (self.n - 1.0)
        )


@dataclass(frozen=True)
class CornerPsd:
    """Low-wavenumber-flattened form ``S(Ω) = A / (Ω² + Ω_c²)`` [m²/(rad/m)].

    ``A/Ω²`` above the corner, flat at ``A/Ω_c²`` below it (finite at Ω = 0): an
    exponentially correlated profile, autocorrelation ``(πA/2Ω_c) e^{−Ω_c |Δs|}`` over Ω ≥ 0.

    Attributes
    ----------
    A : float
        Level [m·rad], > 0 and <= 1 (:data:`MAX_LEVEL`); default DEFAULT_A = 5e-8 (σ ≈ 0.25
        mm over the default band).
    omega_c : float
        Corner wavenumber [rad/m], within [1e-6, 1e6] (:data:`MIN_CORNER`,
        :data:`MAX_CORNER`); default 2π/10 m ≈ 0.628 (λ_c = 10 m).
    """

    A: float = DEFAULT_A
    omega_c: float = _OMEGA_C_CORNER

    def __post_init__(self) -> None:
        _level(self)
        object.__setattr__(self, "omega_c", _corner("omega_c", self.omega_c))

    def __call__(self, wavenumber):
        """``S`` [m²/(rad/m)] at ``wavenumber`` Ω [rad/m] (≥ 0; scalar or array); at most
        ``A/Ω_c²`` <= 1e12, and 0 where Ω² overflows (Ω > 1e154)."""
        w, scalar = _wavenumber(wavenumber, allow_zero=True)
        c2 = self.omega_c**2
        return _out(_finite_psd(w, lambda: self.A / (w**2 + c2)), scalar)

    def variance(self, band=DEFAULT_BAND) -> float:
        """``∫ S dΩ`` over ``band`` [m²]: ``(A/Ω_c)[atan(Ω₂/Ω_c) − atan(Ω₁/Ω_c)]``."""
        lo, hi = _band(band)
        c = self.omega_c
        return self.A / c * (math.atan(hi / c) - math.atan(lo / c))


@dataclass(frozen=True)
class RailPsd:
    """Three-slope railway form ``S(Ω) = A Ω_c² (Ω² + Ω_r²) / (Ω⁴ (Ω² + Ω_c²))`` [m²/(rad/m)].

    Slopes: ``A Ω_r²/Ω⁴`` below Ω_r, ``A/Ω²`` between Ω_r and Ω_c, ``A Ω_c²/Ω⁴`` above Ω_c
    (short waves fall off faster: a machined, ground rail face). With Ω_r = 0 it is the FRA
    profile form ``A Ω_c² / (Ω² (Ω² + Ω_c²))``. Diverges at Ω → 0 (band omega_min > 0).

    Attributes
    ----------
    A : float
        Level [m·rad], > 0 and <= 1 (:data:`MAX_LEVEL`); default DEFAULT_A = 5e-8 (σ ≈ 0.27
        mm over the default band).
    omega_c : float
        Upper corner wavenumber [rad/m] (> omega_r), within [1e-6, 1e6]; default 8.246
        (λ ≈ 0.76 m).
    omega_r : float
        Lower corner wavenumber [rad/m] (0 ≤ omega_r < omega_c), 0 or within [1e-6, 1e6];
        default 0.206 (λ ≈ 30 m). Both defaults are the German high-speed corners scaled ×10
        in wavenumber.
    """

    A: float = DEFAULT_A
    omega_c: float = _OMEGA_C_RAIL
    omega_r: float = _OMEGA_R_RAIL

    def __post_init__(self) -> None:
        _check_two_corners(self, lower_may_be_zero=True)

    def __call__(self, wavenumber):
        """``S`` [m²/(rad/m)] at ``wavenumber`` Ω [rad/m] (> 0; scalar or array)."""
        w, scalar = _wavenumber(wavenumber, allow_zero=False)
        c2, r2 = self.omega_c**2, self.omega_r**2

        def value():
            # A·[Ω_c²/(Ω² + Ω_c²)]·(1 + Ω_r²/Ω²)/Ω²: 0, not inf/inf, where Ω² overflows
            w2 = w**2
            return self.A * (c2 / (w2 + c2)) * (1.0 + r2 / w2) / w2

        return _out(_finite_psd(w, value), scalar)

    def variance(self, band=DEFAULT_BAND) -> float:
        """``∫ S dΩ`` over ``band`` [m²] by partial fractions, with ρ = Ω_r²/Ω_c²:
        ``A[(1−ρ)(1/Ω₁ − 1/Ω₂) + (Ω_r²/3)(1/Ω₁³ − 1/Ω₂³) − ((1−ρ)/Ω_c)(atan(Ω₂/Ω_c) −
        atan(Ω₁/Ω_c))]``."""
        lo, hi = _band(band)
        c, r = self.omega_c, self.omega_r
        rho = (r / c) ** 2
        return _finite_variance(
            lo,
            lambda: (
                self.A
                * (
                    (1.0 - rho) * (1.0 / lo - 1.0 / hi)
                    + r**2 / 3.0 * (lo**-3 - hi**-3)
                    - (1.0 - rho) / c * (math.atan(hi / c) - math.atan(lo / c))
                )
            ),
        )


@dataclass(frozen=True)
class GermanPsd:
    """German high-speed form ``S(Ω) = A Ω_c² / ((Ω² + Ω_r²)(Ω² + Ω_c²))`` [m²/(rad/m)].

    Flat below Ω_r, ``A/Ω²`` between the corners, ``A Ω_c²/Ω⁴`` above Ω_c; finite at Ω = 0.
    For rail track the literature values are Ω_c = 0.8246, Ω_r = 0.0206 rad/m and
    A = 4.032e-7 (low) / 1.080e-6 (high disturbance) m·rad.

    Attributes
    ----------
    A : float
        Level [m·rad], > 0 and <= 1 (:data:`MAX_LEVEL`); default DEFAULT_A = 5e-8 (σ ≈ 0.26
        mm over the default band).
    omega_c : float
        Upper corner wavenumber [rad/m] (> omega_r), within [1e-6, 1e6]; default 8.246
        (λ ≈ 0.76 m).
    omega_r : float
        Lower corner wavenumber [rad/m] (0 < omega_r < omega_c), within [1e-6, 1e6]; default
        0.206 (λ ≈ 30 m).
    """

    A: float = DEFAULT_A
    omega_c: float = _OMEGA_C_RAIL
    omega_r: float = _OMEGA_R_RAIL

    def __post_init__(self) -> None:
        _check_two_corners(self, lower_may_be_zero=False)

    def __call__(self, wavenumber):
        """``S`` [m²/(rad/m)] at ``wavenumber`` Ω [rad/m] (≥ 0; scalar or array); at most
        ``A/Ω_r²`` <= 1e12, and 0 where Ω² overflows."""
        w, scalar = _wavenumber(wavenumber, allow_zero=True)
        c2, r2 = self.omega_c**2, self.omega_r**2

        def value():
            w2 = w**2
            return self.A * c2 / ((w2 + r2) * (w2 + c2))

        return _out(_finite_psd(w, value), scalar)

    def variance(self, band=DEFAULT_BAND) -> float:
        """``∫ S dΩ`` over ``band`` [m²]: ``A Ω_c²/(Ω_c² − Ω_r²) [ΔT_r/Ω_r − ΔT_c/Ω_c]`` with
        ``ΔT_x = atan(Ω₂/Ω_x) − atan(Ω₁/Ω_x)``."""
        lo, hi = _band(band)
        c, r = self.omega_c, self.omega_r
        t_r = math.atan(hi / r) - math.atan(lo / r)
        t_c = math.atan(hi / c) - math.atan(lo / c)
        return self.A * c**2 / (c**2 - r**2) * (t_r / r - t_c / c)


@dataclass(frozen=True)
class CyclesPsd:
    """Adapter for a PSD given per cycle/m: ``S(Ω) = G(Ω/2π) / (2π)`` [m²/(rad/m)].

    Attributes
    ----------
    g : callable
        ``G(f)`` [m²/(cycle/m)] of the spatial frequency ``f`` [cycle/m] (= 1/λ), one-sided,
        vectorised over a NumPy array.
    """

    g: Callable

    def __post_init__(self) -> None:
        if not callable(self.g):
            raise InvalidParameterError(f"g = {self.g!r}: must be a callable G(f) [m²/(cycle/m)]")

    def __call__(self, wavenumber):
        """``S`` [m²/(rad/m)] at ``wavenumber`` Ω [rad/m] (≥ 0; scalar or array)."""
        w, scalar = _wavenumber(wavenumber, allow_zero=True)
        out = self.g(w / _TWO_PI)
        try:
            s = np.asarray(out, dtype=float) / _TWO_PI
        except (TypeError, ValueError):
            s = None
        if s is None or s.shape != w.shape or not np.all(np.isfinite(s) & (s >= 0.0)):
            raise refuse("g", self.g, "a G(f) with finite values >= 0 of f's shape [m²/(cycle/m)]")
        return _out(s, scalar)


@dataclass(frozen=True, eq=False)
class TabulatedPsd:
    """A tabulated PSD (e.g. measured), interpolated linearly in log S over log Ω.

    Attributes
    ----------
    wavenumber : (m,) float array
        Ω [rad/m], finite, strictly increasing, > 0, m ≥ 2. Evaluating outside the table
        raises.
    S : (m,) float array
        S(Ω) [m²/(rad/m)], finite and > 0.

    Both are copied and made read-only; strings, booleans, complex numbers and ragged lists
    are refused by name.
    """

    wavenumber: np.ndarray
    S: np.ndarray

    def __post_init__(self) -> None:
        w = np.array(_real_array("wavenumber", self.wavenumber, "rad/m", positive=True))
        s = np.array(_real_array("S", self.S, "m²/(rad/m)", positive=True))
        if w.size < 2:
            raise refuse("wavenumber", self.wavenumber, "at least 2 values", "rad/m")
        if s.shape != w.shape:
            raise InvalidParameterError(
                f"S has {s.size} values but wavenumber has {w.size}: they must be the same "
                "length [m²/(rad/m)]"
            )
        bad = np.flatnonzero(~(np.diff(w) > 0.0))
        if bad.size:
            i = int(bad[0]) + 1
            raise refuse(
                f"wavenumber[{i}]",
                float(w[i]),
                f"strictly increasing: > wavenumber[{i - 1}] = {float(w[i - 1])!r}",
                "rad/m",
            )
        w.flags.writeable = False
        s.flags.writeable = False
        object.__setattr__(self, "wavenumber", w)
        object.__setattr__(self, "S", s)

    @classmethod
    def from_cycles(cls, f, G) -> TabulatedPsd:
        """From a table in cycles/m: ``f`` [cycle/m], ``G`` [m²/(cycle/m)] → Ω = 2πf,
        S = G/(2π)."""
        f = _real_array("f", f, "cycle/m", positive=True)
        G = _real_array("G", G, "m²/(cycle/m)", positive=True)
        top = np.finfo(float).max / _TWO_PI
        if np.any(f > top):
            raise refuse("f", float(np.max(f)), f"finite and <= {top:g} cycle/m (2πf finite)")
        return cls(f * _TWO_PI, G / _TWO_PI)

    def __call__(self, wavenumber):
        """``S`` [m²/(rad/m)] at ``wavenumber`` Ω [rad/m], within the table's range."""
        w, scalar = _wavenumber(wavenumber, allow_zero=False)
        lo, hi = self.wavenumber[0], self.wavenumber[-1]
        if np.any(w < lo * (1 - 1e-12)) or np.any(w > hi * (1 + 1e-12)):
            raise InvalidParameterError(f"wavenumber must lie within the table [{lo}, {hi}] rad/m")
        logs = np.interp(np.log(w), np.log(self.wavenumber), np.log(self.S))
        return _out(np.exp(logs), scalar)


def _psd_values(psd, w: np.ndarray) -> np.ndarray:
    """``psd(w)`` [m²/(rad/m)] at the wavenumbers ``w`` as a float array of their shape, or
    InvalidParameterError naming ``psd`` unless finite and >= 0 everywhere."""
    out = psd(w)
    raw = np.asarray(out)
    ok = raw.shape == w.shape and raw.dtype.kind in "iuf"
    s = raw.astype(float) if ok else None
    if ok:
        bad = np.flatnonzero(~(np.isfinite(s) & (s >= 0.0)))
        ok = not bad.size
    if not ok:
        where = f" (S({float(w[bad[0]])!r}) = {float(s[bad[0]])!r})" if s is not None else ""
        raise refuse(
            "psd",
            psd,
            f"a vectorised S(Ω) with finite values >= 0 of the wavenumbers' shape{where} "
            "[m²/(rad/m)]",
        )
    return s


def _psd_at(psd, w: float) -> float:
    """``psd(w)`` [m²/(rad/m)] as a float, or InvalidParameterError naming ``psd`` if it is not
    one finite real number >= 0."""
    out = psd(w)
    raw = np.asarray(out)
    v = float(raw.reshape(-1)[0]) if raw.size == 1 and raw.dtype.kind in "iuf" else math.nan
    if not (math.isfinite(v) and v >= 0.0):
        raise refuse(
            "psd",
            psd,
            f"one finite value >= 0 at each wavenumber of the band (S({w!r}) = {show(out)}) "
            "[m²/(rad/m)]",
        )
    return v


def _quad(f, a: float, b: float, **kw) -> tuple[float, float]:
    """``scipy.integrate.quad`` of ``f`` over [a, b] to a relative 1e-10: (value, error
    estimate). QUADPACK's messages are not warnings here (``full_output``); the callers
    judge the error estimate."""
    kw.setdefault("epsabs", 0.0)
    out = scipy.integrate.quad(f, a, b, epsrel=1e-10, full_output=1, **kw)
    return float(out[0]), float(out[1])


def _converged(value: float, error: float, scale: float, psd, band, what: str) -> float:
    """``value`` if finite with ``error`` <= 1e-6 of it (or of 1e-6·``scale``, the size of the
    terms that make it), else InvalidParameterError naming ``psd`` and ``band``."""
    ok = math.isfinite(value) and math.isfinite(error)
    if ok and error > 1e-6 * max(abs(value), 1e-6 * scale):
        ok = False
    if not ok:
        raise InvalidParameterError(
            f"psd = {show(psd)}: {what} over band = {band!r} rad/m did not converge "
            f"(quadrature {value:.6g} ± {error:.3g} m²); S(Ω) must be finite and piecewise "
            "smooth in the band [m²/(rad/m)]"
        )
    return value


def band_variance(psd, band=DEFAULT_BAND) -> float:
    """Variance ``∫ S(Ω) dΩ`` of ``psd`` over ``band`` (omega_min, omega_max) [rad/m], in [m²].

    ``psd`` is a callable S(Ω) [m²/(rad/m)]. Uses the PSD's closed form ``variance(band)``
    when it has one, else adaptive quadrature over ln Ω (to a relative 1e-10; a PSD for
    which it does not converge to 1e-6, or that is not finite and >= 0, is refused by name).
    """
    _psd(psd)
    lo, hi = _band(band)
    exact = getattr(psd, "variance", None)
    if callable(exact):
        return float(exact((lo, hi)))
    value, error = _quad(
        lambda u: _psd_at(psd, math.exp(u)) * math.exp(u), math.log(lo), math.log(hi), limit=400
    )
    return _converged(value, error, abs(value), psd, (lo, hi), "∫ S dΩ")


# --------------------------------------------------------------------------------------------
# synthesis
# --------------------------------------------------------------------------------------------
def _default_components(band: tuple[float, float], length: float) -> int:
    """Components for ΔΩ = π / length: the line spectrum repeats after 2π/ΔΩ = 2 × length."""
    return max(64, math.ceil((band[1] - band[0]) * length / math.pi))


def _cosine_sum(amp: np.ndarray, w: np.ndarray, phase: np.ndarray, spacing: float, n: int):
    """``Σ_k amp_k cos(w_k x_j + phase_k)`` at ``x_j = j·spacing``, j < n.

    Split ``x = x_b + x_l`` into a block start and an offset within the block: the sum is
    ``Re Σ_k [amp_k e^{i(w_k x_b + phase_k)}] e^{i w_k x_l}``, so trigonometry is evaluated
    only K·(block + n/block) times. The k-sum runs through NumPy's own loops (no BLAS), in a
    fixed order, so the result does not depend on threads.
    """
    block = max(1, min(math.isqrt(n) + 1, _BLOCK // (4 * w.size)))
    local = np.exp(1j * np.multiply.outer(w, spacing * np.arange(block)))
    z = np.empty(n)
    for j0 in range(0, n, block):
        m = min(block, n - j0)
        c = amp * np.exp(1j * (w * (spacing * j0) + phase))
        z[j0 : j0 + m] = np.einsum("kb,k->b", local[:, :m], c).real
    return z


def synthesise(
    psd,
    length: float,
    spacing: float = DEFAULT_SPACING,
    band=DEFAULT_BAND,
    *,
    seed,
    n_components: int | None = None,
    method: str = "cosines",
    jitter: bool = True,
    start: float = 0.0,
) -> Profile:
    """A random profile whose one-sided PSD is ``psd`` over ``band``.

    ``z(s) = Σ_k √(2 S(Ω_k) ΔΩ) cos(Ω_k (s − start) + φ_k)`` with ``φ_k ~ U[0, 2π)``: each
    term carries the variance ``S(Ω_k) ΔΩ`` of its slice of the band, so ``var z → ∫ S dΩ``.

    Parameters
    ----------
    psd : callable
        ``S(Ω)`` [m²/(rad/m)] of the angular wavenumber Ω [rad/m], vectorised; e.g.
        :class:`PowerLawPsd`, :class:`CornerPsd`, :class:`RailPsd`, :class:`GermanPsd`.
    length : float
        Track length to cover [m] (> 0); the grid is ``start + k·spacing`` up to
        ``start + length`` (the last point falls short if length is not a multiple).
    spacing : float
        Sample spacing [m]; default 0.01. Must resolve the band: ``omega_max ≤ π/spacing``
        (Nyquist); ≥ 10 samples per shortest wavelength are advisable for interpolation.
        ``length/spacing`` must stay below :data:`MAX_PROFILE_POINTS` = 1e7 points.
    band : (float, float)
        (omega_min, omega_max) [rad/m], 0 < omega_min < omega_max; default (2π/10, 2π/0.1),
        i.e. wavelengths 10 m … 0.1 m.
    seed : int, numpy.random.SeedSequence or numpy.random.Generator
        Explicit seed (keyword, required). An int or SeedSequence gives the same profile bit
        for bit on every call; a Generator is consumed (the phases φ_k first, then the
        jitter offsets u_k).
    n_components : int or None
        Number of cosines (≥ 1, ≤ :data:`MAX_COMPONENTS` = 1e7); default
        ``max(64, ⌈(Ω_max − Ω_min)·length/π⌉)``, i.e. ΔΩ ≈ π/length, so the line spectrum's
        repeat length 2π/ΔΩ is twice the profile. With "cosines", components × points must
        not exceed :data:`MAX_COSINE_WORK` = 1e10 (about a minute).
    method : "cosines" or "ifft"
        "cosines" (default): the sum above, evaluated directly (cost ∝ components × points).
        "ifft": the same sum with Ω_k on the DFT grid ``m·2π/(M·spacing)``, M ≥ number of
        points (no wrap-around inside the profile), evaluated by one inverse FFT; no jitter,
        edge bins weighted by their overlap with the band. Use it for long profiles.
    jitter : bool
        "cosines" only; default True: ``Ω_k = Ω_min + (k + u_k) ΔΩ`` with ``u_k ~ U[0, 1)``
        (one random wavenumber per slice) instead of the slice midpoints. This removes the
        equal line spacing, so the profile does not repeat (up to a phase) after 2π/ΔΩ, and
        makes ``E[var z] = ∫ S dΩ`` exact (no midpoint-rule error).
    start : float
        Track coordinate of the first sample [m]; default 0.
    """
    _psd(psd)
    length = _positive("length", length, "m")
    spacing = _positive("spacing", spacing, "m")
    start = bounded("start", start, "m", magnitude=MAX_START)
    lo, hi = _band(band)
    if hi > math.pi / spacing:
        raise InvalidParameterError(
            f"spacing = {spacing}: must be <= π/omega_max = {math.pi / hi} m to resolve "
            f"band omega_max = {hi} rad/m (Nyquist)"
        )
    points = length / spacing
    if points >= MAX_PROFILE_POINTS:
        raise InvalidParameterError(
            f"length = {length:g} m: with spacing = {spacing:g} m the profile has "
            f"{points:.3g} points; must be < {MAX_PROFILE_POINTS:g} (a shorter length or a "
            "coarser spacing)"
        )
    n = math.floor(points * (1.0 + 1e-12)) + 1
    if n < 4:
        raise InvalidParameterError(
            f"length = {length}: must cover at least 3 spacings ({3 * spacing} m) "
            "so the profile has >= 4 points"
        )
    explicit = n_components is not None
    if n_components is None:
        n_components = _default_components((lo, hi), length)
    n_components = _integer("n_components", n_components, 1)
    if n_components > MAX_COMPONENTS:
        name = "n_components" if explicit else "length"
        value = n_components if explicit else length
        raise InvalidParameterError(
            f"{name} = {value:g}: {n_components} cosines; must be at most {MAX_COMPONENTS:g} "
            "(give fewer n_components)"
        )
    choice("method", method, ("cosines", "ifft"))
    flag("jitter", jitter)
    if method == "cosines" and n_components * n > MAX_COSINE_WORK:
        name = "n_components" if explicit else "length"
        value = n_components if explicit else length
        raise InvalidParameterError(
            f"{name} = {value:g}: {n_components} cosines × {n} points = "
            f"{float(n_components) * n:.3g}; must be <= {MAX_COSINE_WORK:g} for "
            "method='cosines' (use method='ifft', fewer n_components or a shorter length)"
        )
    rng = _rng(seed)
    x = spacing * np.arange(n, dtype=float)
    s = start + x
    if abs(start) > 1e6 * spacing:  # closer to 0, rounding start + x cannot spoil the grid
        ds = np.diff(s)
        mean = (s[-1] - s[0]) / (n - 1)
        if not (np.all(ds > 0.0) and np.all(np.abs(ds - mean) <= 1e-9 * mean)):
            raise refuse(
                "start",
                start,
                f"within ±{1e6 * spacing:g} m with spacing = {spacing:g} m (start + k·spacing "
                "must resolve the spacing to 1e-9)",
            )

    if method == "cosines":
        dw = (hi - lo) / n_components
        phase = rng.uniform(0.0, _TWO_PI, n_components)
        offset = rng.uniform(0.0, 1.0, n_components) if jitter else 0.5
        w = lo + (np.arange(n_components) + offset) * dw
        amp = math.sqrt(2.0 * dw) * np.sqrt(_psd_values(psd, w))
        z = _cosine_sum(amp, w, phase, spacing, n)
    else:
        target = (hi - lo) / n_components
        m_fft = scipy.fft.next_fast_len(max(n, math.ceil(_TWO_PI / (target * spacing))))
        dw = _TWO_PI / (m_fft * spacing)
        m = np.arange(math.floor(lo / dw - 0.5), math.ceil(hi / dw + 0.5) + 1)
        w = m * dw
        weight = np.minimum(w + dw / 2, hi) - np.maximum(w - dw / 2, lo)
        keep = (weight > 0.0) & (m > 0) & (m <= m_fft // 2)
        m, w, weight = m[keep], w[keep], weight[keep]
        phase = rng.uniform(0.0, _TWO_PI, m.size)
        amp = np.sqrt(2.0 * weight) * np.sqrt(_psd_values(psd, w))
        spectrum = np.zeros(m_fft, dtype=complex)
        spectrum[m] = amp * np.exp(1j * phase)
        z = scipy.fft.ifft(spectrum, norm="forward").real[:n]
    if not np.all(np.isfinite(z)):
        raise InvalidParameterError("psd returned non-finite values in the band")
    return Profile(s, z)


# --------------------------------------------------------------------------------------------
# versine
# --------------------------------------------------------------------------------------------
def versine_gain(wavelength, chord):
    """Versine of a unit sine of ``wavelength`` λ [m] on ``chord`` C [m]: ``1 − cos(πC/λ)``.

    Dimensionless; 0 for λ ≫ C, 2 at λ = C (the chord ends sit in the opposite troughs), 0
    again at λ = C/2, C/4, …. Scalars or broadcasting arrays, all finite and > 0.
    """
    lam = np.asarray(wavelength, dtype=float)
    c = np.asarray(chord, dtype=float)
    if not np.all(np.isfinite(lam) & (lam > 0.0)):
        raise InvalidParameterError("wavelength must be finite and > 0 [m]")
    if not np.all(np.isfinite(c) & (c > 0.0)):
        raise InvalidParameterError("chord must be finite and > 0 [m]")
    g = 1.0 - np.cos(np.pi * c / lam)
    return float(g) if g.ndim == 0 else g


def versine(profile: Profile, chord: float = DEFAULT_CHORD) -> np.ndarray:
    """Chord versine ``v(x) = z(x) − ½[z(x − C/2) + z(x + C/2)]`` [m] at every sample of
    ``profile``: the height of the rail at the chord's midpoint above the chord.

    Returns an (n,) array aligned with ``profile.s``; where ``x ± C/2`` falls outside the
    profile the value is **NaN** (not trimmed, so ``v[i]`` belongs to ``s[i]``; use
    ``np.isfinite`` or ``np.nanmax``). On a uniform grid with ``C/2`` a whole number of
    spacings the neighbours are samples; otherwise they are linearly interpolated (error
    ≈ amplitude·(Ω·spacing)²/8 per neighbour).

    Parameters
    ----------
    profile : Profile
        The rail profile.
    chord : float
        Chord length C [m], 2·spacing ≤ C ≤ profile length; default 1.0 (magnet pitch of the
        reference conveyor).
    """
    p = _as_profile(profile)
    chord = _positive("chord", chord, "m")
    if chord > p.length * (1.0 + 1e-12) or chord < 2.0 * p.spacing * (1.0 - 1e-9):
        raise InvalidParameterError(
            f"chord = {chord}: must lie within [2·spacing, profile length] = "
            f"[{2.0 * p.spacing}, {p.length}] m"
        )
    s, z, n = p.s, p.z, len(p)
    half = 0.5 * chord
    v = np.full(n, np.nan)
    shift = half / p.spacing
    k = round(shift)
    if p.is_uniform and abs(shift - k) <= 1e-9 * shift and 1 <= k and 2 * k < n:
        v[k : n - k] = z[k : n - k] - 0.5 * (z[: n - 2 * k] + z[2 * k :])
    else:
        tol = 1e-9 * p.spacing
        ok = (s - half >= s[0] - tol) & (s + half <= s[-1] + tol)
        x = s[ok]
        v[ok] = z[ok] - 0.5 * (np.interp(x - half, s, z) + np.interp(x + half, s, z))
    return v


def versine_variance(psd, chord: float = DEFAULT_CHORD, band=DEFAULT_BAND) -> float:
    """Expected variance of the versine [m²]: ``∫ S(Ω) (1 − cos(ΩC/2))² dΩ`` over ``band``.

    Parameters
    ----------
    psd : callable
        ``S(Ω)`` [m²/(rad/m)], as for :func:`synthesise`.
    chord : float
        Chord C [m], > 0 and <= 1e3 (:data:`MAX_CHORD`); default 1.0.
    band : (float, float)
        (omega_min, omega_max) [rad/m], 0 < omega_min < omega_max <= 1e6
        (:data:`MAX_VERSINE_WAVENUMBER`); default DEFAULT_BAND.

    The weight ``(1 − cos x)²``, ``x = ΩC/2``, has a period 4π/C in Ω. Over the first
    ``8`` periods (where ``x`` is small and the weight ≈ x⁴/4) the integrand is integrated
    as it is, period by period; beyond, as ``(3/2) ∫S − 2 ∫S cos(ΩC/2) + ½ ∫S cos(ΩC)`` with
    QUADPACK's Fourier-weighted rule, whose cost does not grow with the number of periods.
    Relative accuracy about 1e-8; a PSD for which the quadrature does not converge is
    refused by name.
    """
    _psd(psd)
    chord = bounded("chord", chord, "m", 0.0, MAX_CHORD, low_open=True)
    lo, hi = _band(band)
    if hi > MAX_VERSINE_WAVENUMBER:
        raise refuse(
            "band omega_max",
            hi,
            f"<= {MAX_VERSINE_WAVENUMBER:g} rad/m (a wavelength of {_TWO_PI / hi:.3g} m)",
        )
    period = 2.0 * _TWO_PI / chord
    split = min(hi, max(lo, _DIRECT_PERIODS * period))
    terms, errors = [], []
    if split > lo:
        k = range(math.floor(lo / period) + 1, math.ceil(split / period))
        points = [j * period for j in k if lo < j * period < split]
        value, error = _quad(
            lambda w: _psd_at(psd, w) * (1.0 - math.cos(0.5 * w * chord)) ** 2,
            lo,
            split,
            points=points or None,
            limit=50 * (len(points) + 1),
        )
        terms.append(value)
        errors.append(error)
    if hi > split:
        base = band_variance(psd, (split, hi))
        for weight, w_var in ((-2.0, 0.5 * chord), (0.5, chord)):
            value, error = _quad(
                lambda w: _psd_at(psd, w),
                split,
                hi,
                weight="cos",
                wvar=w_var,
                limit=200,
                epsabs=1e-12 * base,
            )
            terms.append(weight * value)
            errors.append(abs(weight) * error)
        terms.append(1.5 * base)
        errors.append(1.5e-10 * base)
    total = math.fsum(terms)
    scale = math.fsum(abs(t) for t in terms)
    total = _converged(total, math.fsum(errors), scale, psd, (lo, hi), "the versine variance")
    return max(total, 0.0)


@dataclass(frozen=True)
class VersineLimit:
    """Result of :func:`limit_versine`.

    Attributes
    ----------
    profile : Profile
        The profile that meets the bound.
    method : str
        "scale" or "reject".
    scale : float
        Factor applied to ``z`` (dimensionless): < 1 if the profile was scaled down, 1 if
        untouched, > 1 only with ``to_bound=True``.
    attempts : int
        Profiles synthesised (1 for "scale"; 0 when a Profile was given).
    max_versine_raw : float
        Largest |versine| of the last unscaled profile [m].
    max_versine : float
        Largest |versine| of ``profile`` [m] (≤ bound).
    bound : float
        The bound [m].
    chord : float
        The chord [m].
    """

    profile: Profile
    method: str
    scale: float
    attempts: int
    max_versine_raw: float
    max_versine: float
    bound: float
    chord: float


def _max_abs_versine(profile: Profile, chord: float) -> float:
    """Largest |versine| [m] where the chord fits (see :func:`_check_chord_fits`)."""
    v = versine(profile, chord)
    return float(np.max(np.abs(v[np.isfinite(v)])))


def _check_chord_fits(profile: Profile, chord: float) -> None:
    """InvalidParameterError naming ``chord`` unless it is shorter than the profile and some
    sample has both chord ends inside the profile (a versine point)."""
    if not chord < profile.length:
        raise refuse(
            "chord",
            chord,
            f"< the profile's length {profile.length!r} m (a versine needs points where the "
            "chord fits)",
        )
    if not np.any(np.isfinite(versine(profile, chord))):
        s = profile.s
        longest = float(np.max(2.0 * np.minimum(s - s[0], s[-1] - s)))
        raise refuse(
            "chord",
            chord,
            f"<= {longest!r} m on this profile (no sample has both chord ends inside it)",
        )


def _scaled_to(profile: Profile, chord: float, bound: float, raw: float):
    """``profile`` scaled so that its largest |versine| (``raw`` [m] now) is at most
    ``bound`` [m] and equal to it to rounding: (scaled profile, factor). The factor is
    rounded down by a margin that doubles until the rescaled versine, which carries its own
    rounding (cancellation in z − ½(z₋ + z₊)), no longer exceeds the bound."""
    factor = bound / raw
    peak_z = float(np.max(np.abs(profile.z)))
    if not (math.isfinite(factor) and math.isfinite(factor * peak_z)):
        raise refuse(
            "to_bound",
            True,
            f"False for this profile: its largest |versine| {raw!r} m cannot be scaled up to "
            f"bound = {bound!r} m with finite z",
        )
    margin = 4.0 * np.finfo(float).eps
    for _ in range(64):
        scale = float(factor * (1.0 - margin))
        scaled = profile.scaled(scale)
        peak = _max_abs_versine(scaled, chord)
        if peak <= bound:
            return scaled, scale
        factor = scale * bound / peak
        margin *= 2.0
    raise refuse("bound", bound, "reachable by scaling this profile")  # pragma: no cover


def limit_versine(
    source,
    bound: float = DEFAULT_VERSINE_BOUND,
    chord: float = DEFAULT_CHORD,
    *,
    method: str = "scale",
    to_bound: bool = False,
    length: float | None = None,
    spacing: float = DEFAULT_SPACING,
    band=DEFAULT_BAND,
    seed=None,
    n_components: int | None = None,
    max_attempts: int = 100,
) -> VersineLimit:
    """A profile whose chord versine stays within ±``bound`` (where the chord fits).

    Methods
    -------
    "scale" (default)
        Multiply the whole profile by ``bound / max|v|`` if the versine exceeds the bound
        (versine is linear in z, so the scaled maximum equals the bound to rounding; the
        factor is rounded down, 4 ulp at first and more if the rescaled versine still exceeds
        the bound, so that ``max_versine <= bound`` holds exactly). The PSD's *shape*
        (slopes, corners) and the profile's Gaussian character are kept; only the level
        falls, by ``scale²`` in S. Deterministic, one synthesis. Chosen as the default
        because the level A of a rail spectrum is its least-known parameter, while the
        allowance is a specification that must hold.
    "reject"
        Synthesise from ``psd`` with successive draws of the seed's Generator until a profile
        meets the bound (attempt 1 equals ``synthesise(psd, …, seed=seed)``). Keeps the
        level, but conditions the sample (biased towards calm profiles) and may never
        succeed when the bound is within ~3 σ_v (see :func:`versine_variance`); raises after
        ``max_attempts``.

    Clipping in the wavenumber domain was rejected: it distorts the PSD exactly at the
    wavelengths the chord is most sensitive to (λ ≈ C) and still guarantees nothing, since
    the peak versine depends on the phases, not only on the amplitudes.

    Parameters
    ----------
    source : Profile or PSD callable
        A profile to bound ("scale" only), or a PSD to synthesise from (then ``length`` and
        ``seed`` are required; ``spacing``, ``band``, ``n_components`` as in
        :func:`synthesise`).
    bound : float
        Allowed |versine| [m], > 0 and <= 1 (:data:`MAX_VERSINE_BOUND`); default 2e-3
        (seed 001: ±2 mm).
    chord : float
        Chord length C [m], at least 2·spacing and shorter than the profile, with at least
        one sample where both chord ends lie on the profile; default 1.0.
    method : "scale" or "reject"
        See above; default "scale".
    to_bound : bool
        "scale" only; default False. If True, also scale *up* so that max|v| equals the bound
        (to rounding, and never above it): the roughest rail of this spectral shape that the
        allowance admits.
    length : float or None
        Profile length [m] when synthesising.
    spacing : float
        Sample spacing [m] when synthesising; default 0.01.
    band : (float, float)
        Wavenumber band [rad/m] when synthesising; default (2π/10, 2π/0.1).
    seed : int, SeedSequence or Generator
        Explicit seed when synthesising.
    n_components : int or None
        Cosines per profile when synthesising; default as :func:`synthesise`.
    max_attempts : int
        "reject" only: profiles to try (≥ 1); default 100.
    """
    bound = bounded("bound", bound, "m", 0.0, MAX_VERSINE_BOUND, low_open=True)
    chord = _positive("chord", chord, "m")
    if method not in ("scale", "reject"):
        raise InvalidParameterError(f"method = {method!r}: must be 'scale' or 'reject'")
    to_bound = flag("to_bound", to_bound)
    max_attempts = _integer("max_attempts", max_attempts, 1)

    if isinstance(source, Profile):
        if method != "scale":
            raise InvalidParameterError(
                "method = 'reject' needs a PSD as source (a given Profile can only be scaled)"
            )
        profile, attempts = source, 0
        _check_chord_fits(profile, chord)
    else:
        if not callable(source):
            raise InvalidParameterError(
                f"source = {source!r}: must be a Profile or a PSD callable S(Ω)"
            )
        if length is None:
            raise InvalidParameterError("length is required [m] when source is a PSD")
        if seed is None:
            raise InvalidParameterError("seed is required (explicit) when source is a PSD")
        rng = _rng(seed)

        def draw() -> Profile:
            return synthesise(source, length, spacing, band, seed=rng, n_components=n_components)

        profile, attempts = draw(), 1
        _check_chord_fits(profile, chord)  # every draw has the same grid
        if method == "reject":
            while _max_abs_versine(profile, chord) > bound:
                if attempts >= max_attempts:
                    try:
                        sigma = (
                            f", versine std ≈ {versine_variance(source, chord, band) ** 0.5:.3g} m"
                        )
                    except InvalidParameterError:
                        sigma = ""
                    raise InvalidParameterError(
                        f"max_attempts = {max_attempts}: no profile met bound = {bound} m "
                        f"(chord {chord} m{sigma}); raise max_attempts or bound, lower the PSD "
                        "level, or use method='scale'"
                    )
                profile, attempts = draw(), attempts + 1

    raw = _max_abs_versine(profile, chord)
    scale = 1.0
    if method == "scale" and raw > 0.0 and (raw > bound or to_bound):
        profile, scale = _scaled_to(profile, chord, bound, raw)
    return VersineLimit(
        profile=profile,
        method=method,
        scale=scale,
        attempts=attempts,
        max_versine_raw=raw,
        max_versine=_max_abs_versine(profile, chord),
        bound=bound,
        chord=chord,
    )
