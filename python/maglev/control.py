"""Controller design for levitation loops: LQR, per-corner PD gains, closed-loop poles, references.

Everything here is slow, rare, design-time work done in Python with SciPy; the controller
that runs every time step lives in the Rust core and only receives the numbers computed here.

Sign conventions follow the package (``docs/model.md``, "Force laws"): the gap ``c`` [m] is
positive when the pole is clear of the rail, the attraction force is positive,
``k_c = -dF/dc > 0`` [N/m] and ``k_i = dF/di > 0`` [N/A]. The per-corner linearised model
about an equilibrium is

    m Δc̈ = k_c Δc − k_i Δi,

i.e. the gap grows when the force falls (the body drops away from the rail), which makes the
open loop unstable with a real pole at +sqrt(k_c / m).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from maglev._maglev import InvalidParameterError
from maglev._validate import finite as _finite
from maglev._validate import positive as _positive

__all__ = [
    "PdGains",
    "Reference",
    "closed_loop_poles",
    "corner_model",
    "liftoff_reference",
    "lqr",
    "pd_gains_lqr",
    "ramp_reference",
    "VoltageGains",
    "voltage_corner_model",
    "voltage_gains_lqr",
]


# --------------------------------------------------------------------------------------------
# validation helpers
# --------------------------------------------------------------------------------------------
def _matrix(name: str, value, ndim: int = 2) -> np.ndarray:
    """Convert ``value`` to a finite float array of ``ndim`` dimensions or raise ValueError."""
    what = "a real number" if ndim == 0 else f"a real {ndim}-D array"
    raw = np.asarray(value, dtype=object) if not isinstance(value, np.ndarray) else value
    if raw.dtype.kind in "USO" and any(
        isinstance(x, str | bytes | bool) for x in np.ravel(raw).tolist()
    ):
        raise InvalidParameterError(f"{name} = {value!r}: must be {what} (not strings or bools)")
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidParameterError(f"{name} must be {what}, got {value!r}") from exc
    if arr.ndim != ndim:
        raise InvalidParameterError(f"{name} must be {what}, got shape {arr.shape}")
    if arr.size == 0:
        raise InvalidParameterError(f"{name} must not be empty, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InvalidParameterError(f"{name} must contain only finite values")
    return arr


def _ndim(value) -> int:
    """Number of dimensions of ``value`` as an array, or -1 when it is not array-like."""
    try:
        return int(np.ndim(value))
    except (TypeError, ValueError):
        return -1


def _check_symmetric(name: str, m: np.ndarray) -> None:
    scale = max(1.0, float(np.max(np.abs(m))))
    if not np.allclose(m, m.T, rtol=1e-10, atol=1e-12 * scale):
        raise InvalidParameterError(f"{name} must be symmetric")


# --------------------------------------------------------------------------------------------
# LQR
# --------------------------------------------------------------------------------------------
def lqr(a, b, q, r) -> tuple[np.ndarray, np.ndarray]:
    """Continuous-time linear-quadratic regulator.

    Minimises J = ∫ (xᵀ Q x + uᵀ R u) dt for ẋ = A x + B u with the state feedback u = −K x.

    Parameters
    ----------
    a : array_like, shape (n, n)
        System matrix A (units of the state per second per unit of the state).
    b : array_like, shape (n, m) or (n,)
        Input matrix B; a 1-D array of length n is taken as a single input column.
    q : array_like, shape (n, n)
        State weight Q, symmetric positive semi-definite (units 1/[state]² relative to ``r``).
    r : float or array_like, shape (m, m)
        Input weight R, symmetric positive definite (a scalar is allowed when m = 1).

    Returns
    -------
    gain : numpy.ndarray, shape (m, n)
        K = R⁻¹ Bᵀ P, to be used as u = −K x.
    riccati : numpy.ndarray, shape (n, n)
        P, the stabilising solution of Aᵀ P + P A − P B R⁻¹ Bᵀ P + Q = 0.

    Raises
    ------
    ValueError
        If a matrix has the wrong shape, is not finite, Q is not symmetric positive
        semi-definite, R is not symmetric positive definite, or no stabilising solution exists
        ((A, B) not stabilisable or (Q, A) not detectable on the imaginary axis).
    """
    a = _matrix("a", a)
    n = a.shape[0]
    if a.shape != (n, n):
        raise InvalidParameterError(f"a must be square (n, n), got shape {a.shape}")
    b = _matrix("b", b, ndim=1 if _ndim(b) == 1 else 2)
    if b.ndim == 1:
        b = b[:, np.newaxis]
    if b.shape[0] != n:
        raise InvalidParameterError(
            f"b must have {n} rows to match a {a.shape}, got shape {b.shape}"
        )
    m = b.shape[1]
    q = _matrix("q", q)
    if q.shape != (n, n):
        raise InvalidParameterError(f"q must have shape ({n}, {n}) to match a, got shape {q.shape}")
    _check_symmetric("q", q)
    if np.min(np.linalg.eigvalsh(q)) < -1e-12 * max(1.0, float(np.max(np.abs(q)))):
        raise InvalidParameterError("q must be positive semi-definite")
    r = _matrix("r", r, ndim=0 if _ndim(r) == 0 else 2)
    r = np.atleast_2d(r)
    if r.shape != (m, m):
        raise InvalidParameterError(
            f"r must have shape ({m}, {m}) to match b {b.shape}, got {r.shape}"
        )
    _check_symmetric("r", r)
    if np.min(np.linalg.eigvalsh(r)) <= 0.0:
        raise InvalidParameterError("r must be positive definite")

    try:
        p = scipy.linalg.solve_continuous_are(a, b, q, r)
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise InvalidParameterError(
            f"no stabilising Riccati solution for these a, b, q, r "
            f"((a, b) must be stabilisable, (q, a) detectable): {exc}"
        ) from exc
    if not np.all(np.isfinite(p)):
        raise InvalidParameterError("no finite stabilising Riccati solution for these a, b, q, r")
    p = 0.5 * (p + p.T)
    gain = np.linalg.solve(r, b.T @ p)
    return gain, p


# --------------------------------------------------------------------------------------------
# per-corner model and PD gains
# --------------------------------------------------------------------------------------------
def corner_model(mass_per_corner: float, k_c: float, k_i: float) -> tuple[np.ndarray, np.ndarray]:
    """State-space matrices of the per-corner linearised levitation model.

    m Δc̈ = k_c Δc − k_i Δi with state x = [Δc [m], Δċ [m/s]] and input u = Δi [A].

    Parameters
    ----------
    mass_per_corner : float
        Mass carried by one magnet m [kg], e.g. body mass / 4. Must be > 0.
    k_c : float
        Gap stiffness k_c = −∂F/∂c [N/m] at the operating point (> 0 for an attraction magnet).
    k_i : float
        Current gain k_i = ∂F/∂i [N/A] at the operating point. Must be > 0.

    Returns
    -------
    (A, B) : tuple of numpy.ndarray, shapes (2, 2) and (2, 1)
        A = [[0, 1], [k_c/m, 0]] [1/s, 1/s²]; B = [[0], [−k_i/m]] [m/(s²·A)].
    """
    m = _positive("mass_per_corner", mass_per_corner, "kg")
    kc = _finite("k_c", k_c, "N/m")
    ki = _positive("k_i", k_i, "N/A")
    a = np.array([[0.0, 1.0], [kc / m, 0.0]])
    b = np.array([[0.0], [-ki / m]])
    return a, b


@dataclass(frozen=True)
class PdGains:
    """PD gap-control gains of one corner: i_ref = i0 + k_p (c − c_ref) + k_d ċ.

    Attributes
    ----------
    k_p : float
        Proportional gain [A/m] (> 0: a larger gap asks for more current).
    k_d : float
        Derivative gain on the measured gap rate [A·s/m] (> 0).
    """

    k_p: float
    k_d: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "k_p", _finite("k_p", self.k_p, "A/m"))
        object.__setattr__(self, "k_d", _finite("k_d", self.k_d, "A·s/m"))

    def __str__(self) -> str:
        return f"k_p = {self.k_p * 1e-3:.4g} A/mm, k_d = {self.k_d * 1e-3:.4g} A·s/mm"


def pd_gains_lqr(
    mass_per_corner: float,
    k_c: float,
    k_i: float,
    q: Sequence[float] = (4e6, 4e2),
    r: float = 0.25,
) -> PdGains:
    """PD gains of one corner from an LQR design on the linearised model (seed 001 Eqs 6–7).

    Parameters
    ----------
    mass_per_corner : float
        Mass carried by one magnet [kg] (> 0), e.g. body mass / 4.
    k_c : float
        Gap stiffness −∂F/∂c [N/m] at the operating point.
    k_i : float
        Current gain ∂F/∂i [N/A] at the operating point (> 0).
    q : pair of float, default (4e6, 4e2)
        Diagonal of the state weight Q: weight on Δc [1/m²] and on Δċ [s²/m²], relative to ``r``.
    r : float, default 0.25
        Weight on Δi [1/A²] (> 0).

    Returns
    -------
    PdGains
        k_p = −K₁ [A/m] and k_d = −K₂ [A·s/m] of the LQR gain K for u = −K x. For the reference
        conveyor corner (70 kg, k_c = 254246 N/m, k_i = 152.32 N/A) about 6003 A/m and
        84.4 A·s/m.

    Raises
    ------
    ValueError
        For a non-positive mass or k_i, a non-finite k_c, a ``q`` that is not two non-negative
        numbers, or a non-positive ``r``.
    """
    a, b = corner_model(mass_per_corner, k_c, k_i)
    try:
        qd = np.array(q, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidParameterError(
            f"q must be two non-negative weights (Δc, Δċ), got {q!r}"
        ) from exc
    if qd.shape != (2,) or not np.all(np.isfinite(qd)) or np.any(qd < 0.0):
        raise InvalidParameterError(
            f"q must be two finite non-negative weights (Δc, Δċ), got {q!r}"
        )
    rr = _positive("r", r, "1/A²")
    gain, _ = lqr(a, b, np.diag(qd), rr)
    return PdGains(k_p=-float(gain[0, 0]), k_d=-float(gain[0, 1]))


def closed_loop_poles(
    mass_per_corner: float,
    k_c: float,
    k_i: float,
    gains: PdGains,
    driver_cutoff: float | None = 500.0,
) -> np.ndarray:
    """Eigenvalues of the per-corner closed loop with a first-order current driver.

    State x = [Δc [m], Δċ [m/s], Δi [A]] with

        m Δc̈  = k_c Δc − k_i Δi,
        dΔi/dt = ω_c (k_p Δc + k_d Δċ − Δi).

    Parameters
    ----------
    mass_per_corner : float
        Mass carried by one magnet [kg] (> 0).
    k_c : float
        Gap stiffness −∂F/∂c [N/m].
    k_i : float
        Current gain ∂F/∂i [N/A] (> 0).
    gains : PdGains
        Proportional [A/m] and derivative [A·s/m] gains.
    driver_cutoff : float or None, default 500.0
        Current-driver cut-off ω_c [rad/s] (> 0). ``None`` means an ideal driver (Δi follows
        its command instantly); then the loop has two states and two poles.

    Returns
    -------
    numpy.ndarray of complex, shape (3,) (or (2,) for an ideal driver)
        Closed-loop poles [rad/s], sorted by real part then imaginary part. The loop is stable
        when all real parts are negative.
    """
    a, b = corner_model(mass_per_corner, k_c, k_i)
    if not isinstance(gains, PdGains):
        raise InvalidParameterError(f"gains must be a PdGains, got {type(gains).__name__}")
    kp, kd = gains.k_p, gains.k_d
    if driver_cutoff is None:
        acl = a + b @ np.array([[kp, kd]])
    else:
        wc = _positive("driver_cutoff", driver_cutoff, "rad/s")
        acl = np.zeros((3, 3))
        acl[:2, :2] = a
        acl[:2, 2:] = b
        acl[2] = [wc * kp, wc * kd, -wc]
    poles = np.linalg.eigvals(acl)
    return poles[np.lexsort((poles.imag, poles.real))]


# --------------------------------------------------------------------------------------------
# reference trajectories
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Reference:
    """Piecewise-linear gap reference c_ref(t), held constant outside its knots.

    Attributes
    ----------
    times : tuple of float
        Knot times [s], strictly increasing, finite.
    values : tuple of float
        Gap reference at each knot [m], finite; same length as ``times`` (at least one knot).

    Calling the reference, ``ref(t)``, evaluates it at ``t`` [s] (a scalar or any array;
    vectorised with numpy.interp) and returns the gap [m] as a float or an array of t's shape.
    """

    times: tuple[float, ...]
    values: tuple[float, ...]

    def __post_init__(self) -> None:
        times = _matrix("times", self.times, ndim=1)
        values = _matrix("values", self.values, ndim=1)
        if times.shape != values.shape:
            raise InvalidParameterError(
                f"times and values must have the same length, got {times.size} and {values.size}"
            )
        if np.any(np.diff(times) <= 0.0):
            raise InvalidParameterError(
                f"times must be strictly increasing, got {tuple(times.tolist())}"
            )
        object.__setattr__(self, "times", tuple(float(x) for x in times))
        object.__setattr__(self, "values", tuple(float(x) for x in values))

    def __call__(self, t):
        """Reference gap [m] at time(s) ``t`` [s]; a float for a scalar ``t``."""
        out = np.interp(np.asarray(t, dtype=float), self.times, self.values)
        return float(out) if np.ndim(out) == 0 else out

    @property
    def t_start(self) -> float:
        """Time of the first knot [s]."""
        return self.times[0]

    @property
    def t_end(self) -> float:
        """Time of the last knot [s]."""
        return self.times[-1]

    def as_arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """The knots as two float arrays (times [s], values [m]), e.g. to hand to the core."""
        return np.array(self.times), np.array(self.values)


def ramp_reference(times: Sequence[float], values: Sequence[float]) -> Reference:
    """A validated piecewise-linear reference through the knots (times [s], values [m]).

    Parameters
    ----------
    times : sequence of float
        Knot times [s], strictly increasing, at least one.
    values : sequence of float
        Gap at each knot [m], same length as ``times``.

    Raises
    ------
    ValueError
        If the lengths differ, a value is not finite, or the times are not strictly increasing.
    """
    return Reference(times=tuple(np.atleast_1d(times)), values=tuple(np.atleast_1d(values)))


def liftoff_reference(
    gap_landing: float = 5e-3,
    gap_nominal: float = 3e-3,
    t_up: tuple[float, float] = (1.0, 2.0),
    t_down: tuple[float, float] = (7.0, 8.0),
    t_end: float = 10.0,
) -> Reference:
    """The lift-off experiment's gap reference (seeds 001/002): up, hold, down.

    The reference holds ``gap_landing`` until ``t_up[0]``, ramps linearly to ``gap_nominal``
    at ``t_up[1]``, holds, ramps back to ``gap_landing`` from ``t_down[0]`` to ``t_down[1]`` and
    holds until ``t_end`` (and beyond).

    Parameters
    ----------
    gap_landing : float, default 5e-3
        Gap on the landing stops [m] (> 0).
    gap_nominal : float, default 3e-3
        Levitated nominal gap [m] (> 0).
    t_up : (float, float), default (1.0, 2.0)
        Start and end of the lift-off ramp [s], 0 ≤ t_up[0] < t_up[1].
    t_down : (float, float), default (7.0, 8.0)
        Start and end of the landing ramp [s], t_up[1] < t_down[0] < t_down[1].
    t_end : float, default 10.0
        End of the run [s], ≥ t_down[1].

    Raises
    ------
    ValueError
        If a gap is not positive or the times are out of order.
    """
    c_land = _positive("gap_landing", gap_landing, "m")
    c_nom = _positive("gap_nominal", gap_nominal, "m")
    try:
        u0, u1 = (float(x) for x in t_up)
        d0, d1 = (float(x) for x in t_down)
    except (TypeError, ValueError) as exc:
        raise InvalidParameterError(
            f"t_up and t_down must each be two times [s], got {t_up!r}, {t_down!r}"
        ) from exc
    te = _finite("t_end", t_end, "s")
    if not all(math.isfinite(x) for x in (u0, u1, d0, d1)):
        raise InvalidParameterError(f"t_up and t_down must be finite [s], got {t_up!r}, {t_down!r}")
    if not 0.0 <= u0 < u1:
        raise InvalidParameterError(f"t_up must satisfy 0 <= t_up[0] < t_up[1] [s], got {t_up!r}")
    if not u1 < d0 < d1:
        raise InvalidParameterError(
            f"t_down must satisfy t_up[1] < t_down[0] < t_down[1] [s], got t_up={t_up!r}, "
            f"t_down={t_down!r}"
        )
    if te < d1:
        raise InvalidParameterError(f"t_end must be >= t_down[1] = {d1} s, got {t_end!r}")
    times = [0.0, u0, u1, d0, d1, te]
    values = [c_land, c_land, c_nom, c_nom, c_land, c_land]
    if u0 == 0.0:
        times, values = times[1:], values[1:]
    if te == d1:
        times, values = times[:-1], values[:-1]
    return Reference(times=tuple(times), values=tuple(values))


# --------------------------------------------------------------------------------------------
# voltage-commanding controllers
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class VoltageGains:
    """State-feedback gains of one corner with a voltage-driven coil:
    ``u = u_bias − k_gap Δc − k_gap_rate Δċ − k_current Δi``, and the closed-loop poles.

    Attributes
    ----------
    k_gap : float
        Gain on the gap error [V/m] (< 0: a larger gap asks for more voltage).
    k_gap_rate : float
        Gain on the gap rate [V·s/m].
    k_current : float
        Gain on the current error [V/A].
    poles : numpy.ndarray of complex (3,)
        Closed-loop poles of the linearised corner [rad/s], sorted by real part.
    """

    k_gap: float
    k_gap_rate: float
    k_current: float
    poles: np.ndarray

    def __str__(self) -> str:
        return (
            f"k_gap = {self.k_gap * 1e-3:.4g} V/mm, k_gap_rate = {self.k_gap_rate * 1e-3:.4g} "
            f"V·s/mm, k_current = {self.k_current:.4g} V/A"
        )


def voltage_corner_model(
    mass_per_corner: float,
    k_c: float,
    k_i: float,
    inductance: float,
    resistance: float,
    flux_d_gap: float | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Linearised corner with its electrical state (seed 000 Eqs 1–2, corrected signs).

    State x = [Δc [m], Δċ [m/s], Δi [A]], input Δu [V]:

        m Δc̈ = k_c Δc − k_i Δi,
        L Δi̇ = Δu − R Δi − (∂ψ/∂c) Δċ,

    with the incremental inductance ``L = ∂ψ/∂i`` and, by reciprocity, ``∂ψ/∂c = −k_i``
    (the default of ``flux_d_gap``): the back-EMF term of seed 000 Eq 2, ``(k_c/k_i) Δċ`` for
    the unsaturated EMS law.

    Parameters
    ----------
    mass_per_corner : float
        Mass carried by the magnet [kg] (> 0).
    k_c, k_i : float
        Gap stiffness −∂F/∂c [N/m] and current gain ∂F/∂i [N/A] (> 0).
    inductance : float
        Incremental inductance ∂ψ/∂i [H] (> 0).
    resistance : float
        Coil resistance [Ω] (> 0).
    flux_d_gap : float or None
        ∂ψ/∂c [Wb/m]; default −k_i (reciprocity).

    Returns
    -------
    (A, B) : numpy.ndarray (3, 3) and (3, 1)
    """
    a2, b2 = corner_model(mass_per_corner, k_c, k_i)
    ind = _positive("inductance", inductance, "H")
    res = _positive("resistance", resistance, "Ω")
    psi_c = -float(k_i) if flux_d_gap is None else _finite("flux_d_gap", flux_d_gap, "Wb/m")
    a = np.zeros((3, 3))
    a[:2, :2] = a2
    a[:2, 2:] = b2
    a[2] = [0.0, -psi_c / ind, -res / ind]
    b = np.array([[0.0], [0.0], [1.0 / ind]])
    return a, b


def voltage_gains_lqr(
    mass_per_corner: float,
    k_c: float,
    k_i: float,
    inductance: float,
    resistance: float,
    *,
    flux_d_gap: float | None = None,
    q: Sequence[float] = (4e6, 4e2, 1.0),
    r: float = 1e-2,
) -> VoltageGains:
    """State-feedback gains on gap, gap rate and current by LQR on
    :func:`voltage_corner_model` (u = −K x), with the closed-loop poles.

    Parameters
    ----------
    mass_per_corner, k_c, k_i, inductance, resistance, flux_d_gap
        See :func:`voltage_corner_model`.
    q : three floats, default (4e6, 4e2, 1)
        Diagonal state weights on Δc [1/m²], Δċ [s²/m²], Δi [1/A²].
    r : float, default 1e-2
        Weight on Δu [1/V²] (> 0).
    """
    a, b = voltage_corner_model(mass_per_corner, k_c, k_i, inductance, resistance, flux_d_gap)
    qd = _matrix("q", q, ndim=1)
    if qd.shape != (3,) or np.any(qd < 0.0):
        raise InvalidParameterError(
            f"q must be three finite non-negative weights (Δc, Δċ, Δi), got {q!r}"
        )
    rr = _positive("r", r, "1/V²")
    gain, _ = lqr(a, b, np.diag(qd), rr)
    poles = np.linalg.eigvals(a - b @ gain)
    poles = poles[np.lexsort((poles.imag, poles.real))]
    return VoltageGains(
        k_gap=float(gain[0, 0]),
        k_gap_rate=float(gain[0, 1]),
        k_current=float(gain[0, 2]),
        poles=poles,
    )
