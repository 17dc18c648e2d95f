"""Discrete-time linear model of a sampled levitation loop, for design and for checking the
simulation: zero-order-hold plant, sampled gain row, optional one-sample delay, discrete
poles, frequency response, gain crossover and phase margin, and the stationary response to
gap-sensor noise.

One corner of a levitated vehicle (the per-corner model of :mod:`maglev.control`) is a
continuous plant ``ẋ = A x + B u`` with a controller that feeds a gain row back on the
sampled state. In this module the feedback is written with the negative-feedback sign of
classical loop analysis, ``u = −F x``:

* current driver (:func:`current_corner_loop`): ``x = [Δc [m], Δċ [m/s], Δi [A]]``,
  ``u = Δi_ref [A]``, ``m Δc̈ = k_c Δc − k_i Δi``, ``dΔi/dt = ω_c (Δi_ref − Δi)``; the PD
  command ``i_ref = i0 + k_p Δc + k_d Δċ`` is ``F = −[k_p, k_d, 0]``;
* voltage coil (:func:`voltage_corner_loop`): :func:`maglev.control.voltage_corner_model`,
  ``u = Δu [V]``, state feedback ``u = −K x``, ``F = K = [k_gap, k_gap_rate, k_current]``;
* voltage coil under the PD through the chopper's inner current loop
  (:func:`current_loop_corner_loop`): ``u = Δi_ref [A]``, ``F = −[k_p, k_d, 0]``.

A :class:`CornerLoop` is that continuous loop: its poles, its loop transfer function broken
at the plant input, ``L(s) = F (sI − A)⁻¹ B`` (closed loop ``1 + L = 0``), and its margins.
:meth:`CornerLoop.sampled` (or :func:`sampled_loop`) gives the :class:`SampledLoop` at period
``T``, as the core simulates it (``maglev.Sampling``): the controller samples the state at
``t = kT`` and holds its command until the next sample (zero-order hold),

    x[k+1] = Φ x[k] + Γ u[k],     Φ = e^{AT},  Γ = ∫₀ᵀ e^{As} ds B,

with ``u[k] = −F x[k]``, or with a one-sample computational delay ``u[k] = −F x[k−1]``:
the state is then augmented with the pending command, ``w = [x; p]``, ``p[k+1] = −F x[k]``
and ``u[k] = p[k]``. Its open loop broken at the plant input is
``L(z) = F (zI − Φ)⁻¹ Γ`` (times ``z⁻¹`` with the delay), evaluated on ``z = e^{jωT}``
for ``0 < ω < π/T``.

For the rigid four-corner conveyor, :func:`conveyor_modal_loops` splits the vehicle into
heave, pitch and roll loops of the per-corner form (modal masses), whose poles are the
conveyor's, and :func:`conveyor_gap_std` predicts a corner's gap scatter under sensor noise;
:func:`critical_period` is the sample period at which a sampled loop loses stability.

Phase margins are in radians (``Margins.phase_margin_deg`` in degrees), frequencies in
rad/s, poles ``z`` dimensionless and their s-plane equivalents ``ln(z)/T`` in 1/s. Every
quantity is a deviation from the operating point (``Δ``), SI units.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np
import scipy.linalg
import scipy.optimize

from maglev._maglev import InvalidParameterError
from maglev._validate import finite, non_negative, positive
from maglev.control import PdGains, VoltageGains, corner_model, voltage_corner_model

if TYPE_CHECKING:  # pragma: no cover
    from maglev.scenarios.conveyor import ConveyorDesign

__all__ = [
    "CornerLoop",
    "Margins",
    "SampledLoop",
    "continuous_margins",
    "conveyor_gap_std",
    "conveyor_modal_loops",
    "corner_loop",
    "critical_period",
    "current_corner_loop",
    "current_loop_corner_loop",
    "current_driver_model",
    "sampled_loop",
    "voltage_corner_loop",
    "zoh",
]

_GRID_POINTS = 4000
"""Log-spaced frequencies on which crossovers are bracketed before they are refined."""


# --------------------------------------------------------------------------------------------
# continuous plant models and the zero-order hold
# --------------------------------------------------------------------------------------------
def current_driver_model(
    mass_per_corner: float, k_c: float, k_i: float, driver_cutoff: float = 500.0
) -> tuple[np.ndarray, np.ndarray]:
    """The per-corner plant with a first-order current driver
    (:func:`maglev.control.corner_model` plus the driver state).

    State ``x = [Δc [m], Δċ [m/s], Δi [A]]``, input ``Δi_ref`` [A]:
    ``m Δc̈ = k_c Δc − k_i Δi``, ``dΔi/dt = ω_c (Δi_ref − Δi)``.

    Parameters
    ----------
    mass_per_corner : float
        Mass carried by one magnet [kg] (> 0).
    k_c : float
        Gap stiffness −∂F/∂c [N/m].
    k_i : float
        Current gain ∂F/∂i [N/A] (> 0).
    driver_cutoff : float, default 500.0
        Driver cut-off ω_c [rad/s] (> 0).

    Returns
    -------
    (A, B) : numpy.ndarray (3, 3) and (3, 1)
    """
    a2, b2 = corner_model(mass_per_corner, k_c, k_i)
    wc = positive("driver_cutoff", driver_cutoff, "rad/s")
    a = np.zeros((3, 3))
    a[:2, :2] = a2
    a[:2, 2:] = b2
    a[2, 2] = -wc
    b = np.array([[0.0], [0.0], [wc]])
    return a, b


def zoh(a, b, period: float) -> tuple[np.ndarray, np.ndarray]:
    """Zero-order-hold discretisation of ``ẋ = A x + B u`` at ``period`` T [s]:
    ``(Φ, Γ) = (e^{AT}, ∫₀ᵀ e^{As} ds B)``, from the exponential of the augmented matrix
    ``[[A, B], [0, 0]] T`` (exact for a singular ``A``).

    Parameters
    ----------
    a : array (n, n)
        System matrix [1/s].
    b : array (n, m)
        Input matrix [state units/(s · input unit)].
    period : float
        Sample period T [s] (> 0).

    Returns
    -------
    (Φ, Γ) : numpy.ndarray (n, n) and (n, m)
    """
    a, b = _plant(a, b)
    t = positive("period", period, "s")
    n, m = b.shape
    aug = np.zeros((n + m, n + m))
    aug[:n, :n] = a * t
    aug[:n, n:] = b * t
    e = scipy.linalg.expm(aug)
    return e[:n, :n], e[:n, n:]


def _plant(a, b) -> tuple[np.ndarray, np.ndarray]:
    a = np.array(a, dtype=float)
    b = np.array(b, dtype=float)
    if b.ndim == 1:
        b = b[:, None]
    if a.ndim != 2 or a.shape[0] != a.shape[1] or b.ndim != 2 or b.shape[0] != a.shape[0]:
        raise InvalidParameterError(
            f"a must be square (n, n) and b (n, m): got shapes {a.shape} and {b.shape}"
        )
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
        raise InvalidParameterError("a and b must be finite")
    return a, b


# --------------------------------------------------------------------------------------------
# margins
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Margins:
    """Gain crossovers and phase margins of a loop transfer function ``L`` (negative
    feedback, ``1 + L = 0``).

    Attributes
    ----------
    crossover : float
        The gain crossover ω_c [rad/s] (``|L(jω_c)| = 1``, or ``|L(e^{jω_c T})| = 1``) with
        the smallest phase margin; NaN when ``|L|`` never crosses 1 in the range searched.
    phase_margin : float
        ``arg(−L)`` at ``crossover`` [rad], in (−π, π]: the phase lag that may be added
        there before the Nyquist plot passes through −1; +inf without a crossover.
    crossovers : tuple of float
        Every gain crossover found [rad/s], ascending.
    phase_margins : tuple of float
        The phase margin at each of them [rad].
    """

    crossover: float
    phase_margin: float
    crossovers: tuple[float, ...] = ()
    phase_margins: tuple[float, ...] = ()

    @property
    def phase_margin_deg(self) -> float:
        """``phase_margin`` in degrees."""
        return math.degrees(self.phase_margin)

    @property
    def delay_margin(self) -> float:
        """The pure time delay [s] that would use up the phase margin at the crossover,
        ``phase_margin / crossover`` (inf without a crossover)."""
        if not math.isfinite(self.crossover):
            return math.inf
        return self.phase_margin / self.crossover


def _margins(response, w_low: float, w_high: float) -> Margins:
    """Crossovers of ``|response(ω)| = 1`` on ``[w_low, w_high]`` [rad/s], bracketed on a
    log grid and refined by Brent's method on ``log |L|``."""
    grid = np.geomspace(w_low, w_high, _GRID_POINTS)
    with np.errstate(divide="ignore"):
        level = np.log(np.abs(response(grid)))

    def f(w: float) -> float:
        with np.errstate(divide="ignore"):
            return float(np.log(np.abs(response(np.array([w]))[0])))

    crossings = []
    for k in np.flatnonzero(np.sign(level[:-1]) * np.sign(level[1:]) < 0.0):
        w = scipy.optimize.brentq(
            f, grid[k], grid[k + 1], xtol=1e-14 * grid[k], rtol=4.0 * np.finfo(float).eps
        )
        crossings.append(float(w))
    crossings += [float(w) for w in grid[level == 0.0]]
    crossings.sort()
    if not crossings:
        return Margins(math.nan, math.inf)
    pm = [float(np.angle(-response(np.array([w]))[0])) for w in crossings]
    k = int(np.argmin(pm))
    return Margins(crossings[k], pm[k], tuple(crossings), tuple(pm))


def _transfer(a: np.ndarray, b: np.ndarray, c: np.ndarray, points: np.ndarray) -> np.ndarray:
    """``c (pI − a)⁻¹ b`` at each complex ``p`` (single input, single output)."""
    n = a.shape[0]
    m = points[:, None, None] * np.eye(n) - a
    x = np.linalg.solve(m, np.broadcast_to(b.astype(complex), (points.size, n, 1)))
    return (c[None, :] @ x)[:, 0, 0]


# --------------------------------------------------------------------------------------------
# the continuous loop
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class CornerLoop:
    """A continuous per-corner levitation loop: plant ``ẋ = A x + B u`` and state feedback
    ``u = −F x`` (negative-feedback sign; see the module docstring).

    Attributes
    ----------
    a : numpy.ndarray (n, n)
        Plant system matrix [1/s].
    b : numpy.ndarray (n, 1)
        Plant input matrix (input a current command [A] or a voltage [V]).
    feedback : numpy.ndarray (n,)
        The row F of ``u = −F x`` [A or V per state unit].
    state_names : tuple of str
        Names of the states, e.g. ``("gap", "gap_rate", "current")`` [m, m/s, A].
    command : {"current", "voltage"}
        What the controller commands: a current [A] (PD on a current driver) or a voltage
        [V] (state feedback on a voltage coil).
    """

    a: np.ndarray
    b: np.ndarray
    feedback: np.ndarray
    state_names: tuple[str, ...] = ("gap", "gap_rate", "current")
    command: str = "current"

    def __post_init__(self) -> None:
        a, b = _plant(self.a, self.b)
        if b.shape[1] != 1:
            raise InvalidParameterError(f"b must have one input column, got shape {b.shape}")
        f = np.array(self.feedback, dtype=float).ravel()
        if f.shape != (a.shape[0],) or not np.all(np.isfinite(f)):
            raise InvalidParameterError(
                f"feedback must be {a.shape[0]} finite gains, got {self.feedback!r}"
            )
        if len(self.state_names) != a.shape[0]:
            raise InvalidParameterError(
                f"state_names must name the {a.shape[0]} states, got {self.state_names!r}"
            )
        if self.command not in ("current", "voltage"):
            raise InvalidParameterError(
                f"command = {self.command!r}: must be one of 'current', 'voltage'"
            )
        for name, value in (("a", a), ("b", b), ("feedback", f)):
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        object.__setattr__(self, "state_names", tuple(self.state_names))

    @property
    def n_states(self) -> int:
        """Number of plant states n."""
        return self.a.shape[0]

    @cached_property
    def closed_loop(self) -> np.ndarray:
        """``A − B F`` [1/s], the closed-loop system matrix."""
        return self.a - self.b @ self.feedback[None, :]

    @cached_property
    def poles(self) -> np.ndarray:
        """Closed-loop poles [1/s], sorted by real part, then imaginary part."""
        return _sorted(np.linalg.eigvals(self.closed_loop))

    @property
    def stable(self) -> bool:
        """Whether every closed-loop pole has a negative real part."""
        return bool(np.all(self.poles.real < 0.0))

    def loop_gain(self, omega) -> np.ndarray:
        """The loop transfer function broken at the plant input, ``L(jω) = F (jωI − A)⁻¹ B``
        (dimensionless), at the angular frequencies ``omega`` [rad/s] (any shape)."""
        w = np.asarray(omega, dtype=float)
        out = _transfer(self.a, self.b, self.feedback, 1j * w.ravel())
        return out.reshape(w.shape)

    def margins(self) -> Margins:
        """Gain crossover [rad/s] and phase margin [rad] of :meth:`loop_gain`, searched from
        1e-4 to 1e4 times the largest open- or closed-loop pole magnitude."""
        scale = _scale(self.a, self.closed_loop)
        return _margins(self.loop_gain, 1e-4 * scale, 1e4 * scale)

    def sampled(self, period: float, delay: bool = False) -> SampledLoop:
        """The loop with its controller sampled at ``period`` T [s] (zero-order hold) and,
        with ``delay``, a one-sample computational delay (default False)."""
        return SampledLoop(self, period, delay)


def _sorted(z: np.ndarray) -> np.ndarray:
    return z[np.lexsort((z.imag, z.real))]


def _scale(*matrices: np.ndarray) -> float:
    return max(1.0, *(float(np.max(np.abs(np.linalg.eigvals(m)))) for m in matrices))


def current_corner_loop(
    mass_per_corner: float,
    k_c: float,
    k_i: float,
    gains: PdGains,
    driver_cutoff: float = 500.0,
) -> CornerLoop:
    """The per-corner PD loop on a first-order current driver (:func:`current_driver_model`),
    ``i_ref = i0 + k_p Δc + k_d Δċ``, i.e. ``F = −[k_p, k_d, 0]``.

    Parameters
    ----------
    mass_per_corner : float
        Mass carried by one magnet [kg] (> 0).
    k_c, k_i : float
        Gap stiffness −∂F/∂c [N/m] and current gain ∂F/∂i [N/A] (> 0).
    gains : maglev.control.PdGains
        k_p [A/m] and k_d [A·s/m].
    driver_cutoff : float, default 500.0
        Driver cut-off ω_c [rad/s] (> 0).
    """
    if not isinstance(gains, PdGains):
        raise InvalidParameterError(f"gains must be a PdGains, got {type(gains).__name__}")
    a, b = current_driver_model(mass_per_corner, k_c, k_i, driver_cutoff)
    return CornerLoop(a, b, np.array([-gains.k_p, -gains.k_d, 0.0]), command="current")


def voltage_corner_loop(
    mass_per_corner: float,
    k_c: float,
    k_i: float,
    inductance: float,
    resistance: float,
    gains: VoltageGains,
    flux_d_gap: float | None = None,
) -> CornerLoop:
    """The per-corner state-feedback loop on a voltage coil
    (:func:`maglev.control.voltage_corner_model`), ``u = −K x``,
    ``F = [k_gap, k_gap_rate, k_current]``.

    Parameters
    ----------
    mass_per_corner : float
        Mass carried by one magnet [kg] (> 0).
    k_c, k_i : float
        Gap stiffness −∂F/∂c [N/m] and current gain ∂F/∂i [N/A] (> 0).
    inductance : float
        Incremental inductance ∂ψ/∂i [H] (> 0).
    resistance : float
        Coil resistance [Ω] (> 0).
    gains : maglev.control.VoltageGains
        k_gap [V/m], k_gap_rate [V·s/m], k_current [V/A].
    flux_d_gap : float or None
        ∂ψ/∂c [Wb/m]; default −k_i (reciprocity).
    """
    if not isinstance(gains, VoltageGains):
        raise InvalidParameterError(f"gains must be a VoltageGains, got {type(gains).__name__}")
    a, b = voltage_corner_model(mass_per_corner, k_c, k_i, inductance, resistance, flux_d_gap)
    f = np.array([gains.k_gap, gains.k_gap_rate, gains.k_current])
    return CornerLoop(a, b, f, command="voltage")


def current_loop_corner_loop(
    mass_per_corner: float,
    k_c: float,
    k_i: float,
    inductance: float,
    resistance: float,
    current_loop_gain: float,
    gains: PdGains,
    flux_d_gap: float | None = None,
) -> CornerLoop:
    """The per-corner PD loop on a voltage coil with the chopper's inner current loop
    ``u = R i_ref + g (i_ref − i)``: with :func:`maglev.control.voltage_corner_model`,
    ``L Δi̇ = (R + g)(Δi_ref − Δi) − (∂ψ/∂c) Δċ``; state ``[Δc, Δċ, Δi]``, input
    ``Δi_ref`` [A], ``F = −[k_p, k_d, 0]``.

    Parameters
    ----------
    mass_per_corner, k_c, k_i, inductance, resistance, flux_d_gap
        As for :func:`voltage_corner_loop` [kg, N/m, N/A, H, Ω, Wb/m].
    current_loop_gain : float
        Inner current-loop gain g [V/A] (> 0).
    gains : maglev.control.PdGains
        k_p [A/m] and k_d [A·s/m].
    """
    if not isinstance(gains, PdGains):
        raise InvalidParameterError(f"gains must be a PdGains, got {type(gains).__name__}")
    a, b = voltage_corner_model(mass_per_corner, k_c, k_i, inductance, resistance, flux_d_gap)
    g = positive("current_loop_gain", current_loop_gain, "V/A")
    # u = (R + g) Δi_ref − g Δi: the input column scales by R + g, the current row loses g/L.
    a[2, 2] -= g * b[2, 0]
    b = b * (float(resistance) + g)
    return CornerLoop(a, b, np.array([-gains.k_p, -gains.k_d, 0.0]), command="current")


def corner_loop(
    design: ConveyorDesign, mass: float | None = None, gap_stiffness_factor: float = 1.0
) -> CornerLoop:
    """The per-corner loop of a :class:`maglev.scenarios.ConveyorDesign` at its nominal gap.

    Mass ``design.corner_mass`` [kg]; ``k_c``, ``k_i`` (and for ``coil="voltage"`` the
    incremental inductance ∂ψ/∂i and ∂ψ/∂c) of ``design.magnet_law()`` at
    ``design.equilibrium_current``; gains ``design.gains`` with ``design.driver_cutoff``, or
    ``design.voltage_gains`` with ``design.coil_resistance`` — or, for a voltage coil under
    the PD (``voltage_control="pd"``), ``design.gains`` around the inner current loop of
    gain ``design.current_loop_gain`` (:func:`current_loop_corner_loop`).

    Parameters
    ----------
    design : ConveyorDesign
        The design.
    mass : float or None
        Mass [kg] of the loop instead of ``design.corner_mass`` (a modal mass, see
        :func:`conveyor_modal_loops`); default None.
    gap_stiffness_factor : float
        Factor on ``k_c`` (dimensionless, > 0); default 1.
    """
    law = design.magnet_law()
    i0, c0 = design.equilibrium_current, design.gap_nominal
    m = design.corner_mass if mass is None else positive("mass", mass, "kg")
    factor = positive("gap_stiffness_factor", gap_stiffness_factor, "")
    if design.coil == "voltage" and getattr(design, "voltage_control", None) == "pd":
        e = law.evaluate(i0, c0)
        return current_loop_corner_loop(
            m,
            factor * float(-e.lift_d_gap),
            float(e.lift_d_current),
            float(e.flux_linkage_d_current),
            design.coil_resistance,
            design.current_loop_gain,
            design.gains,
            flux_d_gap=float(e.flux_linkage_d_gap),
        )
    if design.coil == "voltage":
        gains = design.voltage_gains  # raises if the law has no flux linkage
        e = law.evaluate(i0, c0)
        return voltage_corner_loop(
            m,
            factor * float(-e.lift_d_gap),
            float(e.lift_d_current),
            float(e.flux_linkage_d_current),
            design.coil_resistance,
            gains,
            flux_d_gap=float(e.flux_linkage_d_gap),
        )
    _, k_c, k_i = law.gains(i0, c0)
    return current_corner_loop(m, factor * k_c, k_i, design.gains, design.driver_cutoff)


def conveyor_modal_loops(design: ConveyorDesign) -> dict[str, CornerLoop]:
    """The rigid four-corner conveyor's levitation loops as three per-corner loops.

    With the corners at ``(±a, ±b)`` about the centre of mass and a diagonal inertia, every
    magnet running the same controller, the corner gaps split into heave (all four
    together), pitch (front against rear), roll (left against right) and twist (which does
    not move the body). Each of the first three is the per-corner loop with a modal mass and
    gap stiffness:

    * heave: ``m = M/4``, ``k_c``;
    * pitch: ``m = I_yy/(4a²)``, ``k_c (1 + e²/a²)`` with ``e² = L²/12 · (1 − 1/N²)`` the
      mean square offset of the N pole-face segments of length L/N along x;
    * roll: ``m = I_xx/(4b²)``, ``k_c`` (the segments lie along x).

    Parameters
    ----------
    design : ConveyorDesign
        A rigid design (``secondary_stiffness=None``) with a diagonal inertia (default: the
        uniform box).

    Returns
    -------
    dict
        ``{"heave": CornerLoop, "pitch": CornerLoop, "roll": CornerLoop}``.
    """
    from maglev.model import box_inertia
    from maglev.scenarios.conveyor import BODY_SIZE, CORNERS

    if design.secondary_stiffness is not None:
        raise InvalidParameterError(
            "conveyor_modal_loops: needs the rigid conveyor (secondary_stiffness=None)"
        )
    inertia = box_inertia(design.mass, BODY_SIZE) if design.inertia is None else design.inertia
    inertia = np.asarray(inertia, dtype=float)
    if inertia.shape == (3,):
        inertia = np.diag(inertia)
    if inertia.shape != (3, 3) or np.any(np.abs(inertia - np.diag(np.diag(inertia))) > 0.0):
        raise InvalidParameterError(
            "conveyor_modal_loops: needs a diagonal inertia (principal axes along x, y, z)"
        )
    xs = {abs(x) for x, _ in CORNERS.values()}
    ys = {abs(y) for _, y in CORNERS.values()}
    a, b = xs.pop(), ys.pop()
    n = design.n_segments
    e2 = design.pole_length**2 / 12.0 * (1.0 - 1.0 / n**2)
    return {
        "heave": corner_loop(design),
        "pitch": corner_loop(design, inertia[1, 1] / (4.0 * a * a), 1.0 + e2 / (a * a)),
        "roll": corner_loop(design, inertia[0, 0] / (4.0 * b * b)),
    }


def conveyor_gap_std(
    design: ConveyorDesign,
    noise_std: float,
    period: float | None = None,
    delay: bool | None = None,
) -> float:
    """Stationary standard deviation [m] of each corner's gap of the rigid conveyor at the
    sample instants, for independent white gap-sensor noise of ``noise_std`` [m] at the four
    corners: ``√((σ_h² + σ_p² + σ_r²)/4)`` with ``σ_mode`` :meth:`SampledLoop.gap_std` of
    each :func:`conveyor_modal_loops` loop (the modal noise of four independent sensors has
    standard deviation ``noise_std/2``).

    Parameters
    ----------
    design : ConveyorDesign
        A rigid design.
    noise_std : float
        Sensor noise standard deviation σ [m] (≥ 0).
    period, delay : float or None, bool or None
        Sample period [s] and delay; default the design's (see :func:`sampled_loop`).
    """
    period = design.sample_period if period is None else period
    if period is None:
        raise InvalidParameterError("period: missing (the sample period T [s], > 0)")
    delay = design.sample_delay if delay is None else delay
    var = sum(
        SampledLoop(loop, period, delay).gap_std(noise_std) ** 2
        for loop in conveyor_modal_loops(design).values()
    )
    return float(math.sqrt(var / 4.0))


def _loop(loop_or_design) -> CornerLoop:
    if isinstance(loop_or_design, CornerLoop):
        return loop_or_design
    if hasattr(loop_or_design, "magnet_law") and hasattr(loop_or_design, "coil"):
        return corner_loop(loop_or_design)
    raise InvalidParameterError(
        f"expected a CornerLoop or a ConveyorDesign, got {type(loop_or_design).__name__}"
    )


# --------------------------------------------------------------------------------------------
# the sampled loop
# --------------------------------------------------------------------------------------------
class SampledLoop:
    """A :class:`CornerLoop` with its controller sampled at period T (zero-order hold) and an
    optional one-sample computational delay; the discrete-time linear model of what the
    core simulates with ``maglev.Sampling(period, delay)``.

    Parameters
    ----------
    loop : CornerLoop
        The continuous loop.
    period : float
        Sample period T [s] (> 0).
    delay : bool, default False
        One-sample computational delay: the command computed at sample k acts from sample
        k + 1 on.

    Attributes
    ----------
    loop : CornerLoop
    period : float
        T [s].
    delay : bool
    phi, gamma : numpy.ndarray (n, n), (n, 1)
        The zero-order-hold plant, :func:`zoh`.
    a_open, b_open, c_open : numpy.ndarray
        The open loop broken at the plant input, ``L(z) = c_open (zI − a_open)⁻¹ b_open``:
        without delay ``(Φ, Γ, F)``; with it, on ``w = [x; p]``,
        ``([[Φ, 0], [−F, 0]], [Γ; 0], [0, −1])``.
    a_closed : numpy.ndarray (n, n) or (n + 1, n + 1)
        ``a_open − b_open c_open``: ``w[k+1] = a_closed w[k]``.
    """

    def __init__(self, loop: CornerLoop, period: float, delay: bool = False) -> None:
        if not isinstance(loop, CornerLoop):
            raise InvalidParameterError(f"loop must be a CornerLoop, got {type(loop).__name__}")
        if not isinstance(delay, bool | np.bool_):
            raise TypeError(f"delay = {delay!r}: must be a bool")
        self.loop = loop
        self.period = positive("period", period, "s")
        self.delay = bool(delay)
        self.phi, self.gamma = zoh(loop.a, loop.b, self.period)
        n = loop.n_states
        f = loop.feedback
        if self.delay:
            a_open = np.zeros((n + 1, n + 1))
            a_open[:n, :n] = self.phi
            a_open[n, :n] = -f
            b_open = np.vstack([self.gamma, [[0.0]]])
            c_open = np.zeros(n + 1)
            c_open[n] = -1.0
        else:
            a_open, b_open, c_open = self.phi.copy(), self.gamma.copy(), f.copy()
        self.a_open, self.b_open, self.c_open = a_open, b_open, c_open
        self.a_closed = a_open - b_open @ c_open[None, :]
        for m in (self.phi, self.gamma, self.a_open, self.b_open, self.c_open, self.a_closed):
            m.setflags(write=False)

    def __repr__(self) -> str:
        return (
            f"<SampledLoop T = {self.period:g} s{', delayed' if self.delay else ''}, "
            f"{self.loop.command} command, max |z| = {self.spectral_radius:.6g}>"
        )

    @property
    def state_names(self) -> tuple[str, ...]:
        """Names of the discrete state ``w``: the plant's, and ``"pending"`` (the command
        [A or V] computed at the last sample) with the delay."""
        return self.loop.state_names + (("pending",) if self.delay else ())

    @property
    def n_states(self) -> int:
        """Length of the discrete state ``w`` (n, or n + 1 with the delay)."""
        return self.a_closed.shape[0]

    @cached_property
    def poles(self) -> np.ndarray:
        """Closed-loop discrete poles z (dimensionless), sorted by |z|, then angle."""
        z = np.linalg.eigvals(self.a_closed)
        return z[np.lexsort((np.angle(z), np.abs(z)))]

    @property
    def spectral_radius(self) -> float:
        """Largest |z| of the closed-loop poles."""
        return float(np.max(np.abs(self.poles)))

    @property
    def stable(self) -> bool:
        """Whether every closed-loop pole lies inside the unit circle, |z| < 1."""
        return self.spectral_radius < 1.0

    @property
    def s_poles(self) -> np.ndarray:
        """The equivalent s-plane poles ``ln(z)/T`` [1/s] (principal logarithm: imaginary
        parts within ±π/T; a pole at z = 0 gives −inf), in the order of :attr:`poles`."""
        with np.errstate(divide="ignore"):
            return np.log(self.poles.astype(complex)) / self.period

    @property
    def dominant_s_pole(self) -> complex:
        """The equivalent s-plane pole [1/s] of the largest |z| (the slowest decay; of a
        complex pair, the one with a positive imaginary part)."""
        s = self.s_poles
        k = np.flatnonzero(np.isclose(np.abs(self.poles), self.spectral_radius, rtol=1e-12))
        return complex(s[k[np.argmax(s[k].imag)]])

    def loop_gain(self, omega) -> np.ndarray:
        """The loop transfer function broken at the plant input on the unit circle,
        ``L(e^{jωT})`` (dimensionless), at the angular frequencies ``omega`` [rad/s]."""
        w = np.asarray(omega, dtype=float)
        z = np.exp(1j * w.ravel() * self.period)
        return _transfer(self.a_open, self.b_open, self.c_open, z).reshape(w.shape)

    def margins(self) -> Margins:
        """Gain crossover [rad/s] and phase margin [rad] of :meth:`loop_gain`, searched from
        1e-4 times the largest open- or closed-loop pole magnitude of the continuous loop up
        to just below the Nyquist frequency π/T."""
        scale = _scale(self.loop.a, self.loop.closed_loop)
        nyquist = math.pi / self.period
        return _margins(self.loop_gain, min(1e-4 * scale, 1e-4 * nyquist), nyquist * (1 - 1e-9))

    def initial_state(self, x0) -> np.ndarray:
        """The discrete state ``w[0]`` for a plant state ``x0`` (n entries, units of
        :attr:`CornerLoop.state_names`): with the delay, the pending command is 0 (the
        controller had held the operating-point command before the first sample)."""
        x0 = np.asarray(x0, dtype=float).ravel()
        if x0.shape == (self.n_states,):
            return x0.copy()
        if x0.shape != (self.loop.n_states,):
            raise InvalidParameterError(
                f"x0 must have {self.loop.n_states} (or {self.n_states}) entries, got "
                f"shape {x0.shape}"
            )
        return np.concatenate([x0, np.zeros(self.n_states - x0.size)])

    def response(self, x0, n_samples: int) -> np.ndarray:
        """The free response ``w[k] = a_closedᵏ w[0]`` at ``t = kT``, k = 0 … ``n_samples``.

        Parameters
        ----------
        x0 : array (n,) or (n + 1,)
            Initial plant state (see :meth:`initial_state`) or discrete state.
        n_samples : int
            Number of steps (≥ 0).

        Returns
        -------
        numpy.ndarray (n_samples + 1, n_states)
        """
        if isinstance(n_samples, bool) or not isinstance(n_samples, int | np.integer):
            raise InvalidParameterError(f"n_samples = {n_samples!r}: must be an integer >= 0")
        if n_samples < 0:
            raise InvalidParameterError(f"n_samples = {n_samples}: must be >= 0")
        w = np.empty((int(n_samples) + 1, self.n_states))
        w[0] = self.initial_state(x0)
        for k in range(int(n_samples)):
            w[k + 1] = self.a_closed @ w[k]
        return w

    def commands(self, states) -> np.ndarray:
        """The command deviation [A or V] acting during each sample interval
        ``[kT, (k+1)T)`` for discrete states ``states`` (…, n_states): ``−F x[k]``, or with
        the delay the pending ``p[k]``."""
        s = np.asarray(states, dtype=float)
        return -(s @ self.c_open) if not self.delay else s[..., -1]

    @cached_property
    def noise_input(self) -> np.ndarray:
        """How white gap-sensor noise ``v[k]`` [m] enters: ``w[k+1] = a_closed w[k] +
        noise_input v[k]`` (the controller reads ``Δc + v``, so its command changes by
        ``−F₀ v``)."""
        n = self.loop.n_states
        f0 = float(self.loop.feedback[0])
        if self.delay:
            g = np.zeros(n + 1)
            g[n] = -f0
        else:
            g = -self.gamma[:, 0] * f0
        g.setflags(write=False)
        return g

    def covariance(self, noise_std: float) -> np.ndarray:
        """Stationary covariance of ``w`` at the sample instants under white gap-sensor
        noise of standard deviation ``noise_std`` [m] (≥ 0), from the discrete Lyapunov
        equation ``P = a_closed P a_closedᵀ + σ² g gᵀ``. Quantisation by a step q acts
        approximately as added noise of variance q²/12 when the gap moves across several
        steps between samples. Needs a stable loop."""
        sigma = non_negative("noise_std", noise_std, "m")
        if not self.stable:
            raise InvalidParameterError(
                f"covariance: the sampled loop is unstable (max |z| = {self.spectral_radius})"
            )
        g = self.noise_input[:, None]
        # The states span m … A and V: balance a_closed (a = D b D⁻¹, D diagonal) so that
        # the Kronecker solve is well conditioned, then scale back.
        b, (scale, _) = scipy.linalg.matrix_balance(self.a_closed, permute=False, separate=True)
        outer = np.outer(scale, scale)
        p = scipy.linalg.solve_discrete_lyapunov(b, sigma**2 * (g @ g.T) / outer) * outer
        return 0.5 * (p + p.T)

    def gap_std(self, noise_std: float) -> float:
        """Stationary standard deviation of the gap [m] at the sample instants for white
        gap-sensor noise ``noise_std`` [m] (see :meth:`covariance`)."""
        return float(math.sqrt(max(self.covariance(noise_std)[0, 0], 0.0)))


def sampled_loop(loop_or_design, period: float | None = None, delay: bool | None = None):
    """The :class:`SampledLoop` of a :class:`CornerLoop` or of a
    :class:`maglev.scenarios.ConveyorDesign` (see :func:`corner_loop`).

    Parameters
    ----------
    loop_or_design : CornerLoop or ConveyorDesign
        The continuous loop, or the design it comes from.
    period : float or None
        Sample period T [s] (> 0); default the design's ``sample_period`` (required for a
        CornerLoop or a continuous design).
    delay : bool or None
        One-sample computational delay; default the design's ``sample_delay`` (False for a
        CornerLoop).
    """
    loop = _loop(loop_or_design)
    if period is None:
        period = getattr(loop_or_design, "sample_period", None)
        if period is None:
            raise InvalidParameterError("period: missing (the sample period T [s], > 0)")
    if delay is None:
        delay = bool(getattr(loop_or_design, "sample_delay", False))
    return SampledLoop(loop, finite("period", period, "s"), delay)


def critical_period(loop_or_design, delay: bool | None = None) -> float:
    """The shortest sample period T* [s] at which the sampled loop is no longer stable
    (its largest |z| reaches 1): the loop is stable for every T < T*.

    Searched on a log grid of periods (25 a decade) from 1e-3 to 1e2 over the largest
    continuous pole magnitude, refined by Brent's method to 1e-10 relative.

    Parameters
    ----------
    loop_or_design : CornerLoop or ConveyorDesign
        A loop whose continuous closed loop is stable.
    delay : bool or None
        With a one-sample delay; default the design's ``sample_delay`` (False for a
        CornerLoop).

    Raises
    ------
    maglev.InvalidParameterError
        If the continuous loop is unstable, or the sampled loop stays stable over the range.
    """
    loop = _loop(loop_or_design)
    if delay is None:
        delay = bool(getattr(loop_or_design, "sample_delay", False))
    if not loop.stable:
        raise InvalidParameterError("critical_period: the continuous loop is not stable")
    scale = _scale(loop.a, loop.closed_loop)

    def excess(t: float) -> float:
        return SampledLoop(loop, t, delay).spectral_radius - 1.0

    grid = np.geomspace(1e-3 / scale, 1e2 / scale, 126)
    if excess(grid[0]) >= 0.0:
        raise InvalidParameterError(
            f"critical_period: the sampled loop is unstable already at T = {grid[0]:g} s"
        )
    for t0, t1 in zip(grid[:-1], grid[1:], strict=True):
        if excess(t1) >= 0.0:
            return float(scipy.optimize.brentq(excess, t0, t1, xtol=1e-15, rtol=1e-10))
    raise InvalidParameterError(
        f"critical_period: the sampled loop stays stable up to T = {grid[-1]:g} s"
    )


def continuous_margins(loop_or_design) -> Margins:
    """Gain crossover [rad/s] and phase margin [rad] of the continuous loop ``L(jω)`` of a
    :class:`CornerLoop` or a :class:`maglev.scenarios.ConveyorDesign`
    (:meth:`CornerLoop.margins`)."""
    return _loop(loop_or_design).margins()
