"""Magnet parts as the model spec names them: force laws, coils and gap controllers.

The laws are evaluated by the Rust core (``maglev._maglev.ForceLawCore``), the same code
that runs inside the time loop; these classes hold the parameters, validate them, and give
controller design (equilibrium, linearisation) the core's values and partials. SI units
throughout (A, m, N, V, Ω, H, Wb). Sign conventions: attraction F > 0,
``k_c = −∂F/∂c > 0``, ``k_i = ∂F/∂i > 0``; guidance is the force along the rail's lateral
axis (+ left), restoring.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from maglev._maglev import ForceLawCore, InvalidParameterError
from maglev._validate import finite, non_negative, positive
from maglev.control import Reference

#: Names of the arrays :meth:`LawEvaluation` holds, as the core returns them.
_LAW_FIELDS = (
    "lift",
    "lift_d_current",
    "lift_d_gap",
    "lift_d_lateral",
    "guidance",
    "guidance_d_current",
    "guidance_d_gap",
    "guidance_d_lateral",
    "flux_linkage",
    "flux_linkage_d_current",
    "flux_linkage_d_gap",
    "flux_linkage_d_lateral",
)


@dataclass(frozen=True)
class LawEvaluation:
    """A force law evaluated on broadcast arrays of current, gap and lateral offset.

    Attributes
    ----------
    lift, guidance : numpy.ndarray
        Lift (attraction) [N] and guidance (lateral, along +y) force [N].
    flux_linkage : numpy.ndarray
        Coil flux linkage [Wb] (0 where the law has none).
    lift_d_current, lift_d_gap, lift_d_lateral, … : numpy.ndarray
        First partial derivatives [N/A, N/m, N/m; Wb/A = H, Wb/m].
    clamped : numpy.ndarray of uint8
        Table axes clamped at their edge (bits 1 current, 2 gap, 4 lateral); 0 for analytic
        laws.
    """

    lift: np.ndarray
    lift_d_current: np.ndarray
    lift_d_gap: np.ndarray
    lift_d_lateral: np.ndarray
    guidance: np.ndarray
    guidance_d_current: np.ndarray
    guidance_d_gap: np.ndarray
    guidance_d_lateral: np.ndarray
    flux_linkage: np.ndarray
    flux_linkage_d_current: np.ndarray
    flux_linkage_d_gap: np.ndarray
    flux_linkage_d_lateral: np.ndarray
    clamped: np.ndarray

    @property
    def out_of_range(self) -> np.ndarray:
        """Where any table axis was clamped (bool)."""
        return self.clamped != 0


def _scalar_or_array(a: np.ndarray, scalar: bool):
    return float(a.reshape(())) if scalar else a


class _CoreLaw:
    """What every law shares: evaluation through the core's implementation."""

    def spec(self) -> dict:  # pragma: no cover - every law overrides it
        raise NotImplementedError

    @cached_property
    def _core(self) -> ForceLawCore:
        return ForceLawCore(json.dumps(self.spec()))

    def evaluate(self, current, gap, lateral=0.0) -> LawEvaluation:
        """Lift, guidance, flux linkage and all first partials at ``current`` [A], ``gap``
        [m] and lateral offset ``lateral`` [m] (NumPy broadcasting), from the core."""
        i, c, y = np.broadcast_arrays(
            np.asarray(current, dtype=float),
            np.asarray(gap, dtype=float),
            np.asarray(lateral, dtype=float),
        )
        shape = i.shape
        raw = self._core.evaluate(
            np.ascontiguousarray(i.ravel()),
            np.ascontiguousarray(c.ravel()),
            np.ascontiguousarray(y.ravel()),
        )
        values = {k: np.asarray(raw[k]).reshape(shape) for k in (*_LAW_FIELDS, "clamped")}
        return LawEvaluation(**values)

    def force(self, current, gap, lateral=0.0):
        """Attraction (lift) force [N] at ``current`` [A], ``gap`` [m] and ``lateral`` [m]
        (NumPy broadcasting; a float for scalar inputs)."""
        scalar = all(np.ndim(v) == 0 for v in (current, gap, lateral))
        return _scalar_or_array(self.evaluate(current, gap, lateral).lift, scalar)

    def gains(self, current: float, gap: float) -> tuple[float, float, float]:
        """``(F, k_c, k_i)`` [N, N/m, N/A] at the operating point (seed 001 Eq 5)."""
        e = self.evaluate(current, gap)
        return float(e.lift), float(-e.lift_d_gap), float(e.lift_d_current)

    def equilibrium_current(self, force: float, gap: float) -> float:
        """Current [A] that produces ``force`` [N] at ``gap`` [m] and no lateral offset."""
        i = self._core.equilibrium_current(finite("force", force, "N"), finite("gap", gap, "m"))
        if i is None:
            raise ValueError(
                f"no current of {type(self).__name__} gives {force} N at gap = {gap} m "
                "(outside the law's range)"
            )
        return i

    def linearised(self, current: float, gap: float) -> LinearLaw:
        """The tangent law at ``(current, gap)`` and no lateral offset: force, gains,
        incremental inductance ∂ψ/∂i and lateral stiffness −∂F_y/∂y from the core."""
        e = self.evaluate(current, gap)
        return LinearLaw(
            f0=float(e.lift),
            k_c=float(-e.lift_d_gap),
            k_i=float(e.lift_d_current),
            c0=float(gap),
            i0=float(current),
            inductance=max(float(e.flux_linkage_d_current), 0.0),
            lateral_stiffness=max(float(-e.guidance_d_lateral), 0.0),
        )

    @property
    def has_flux(self) -> bool:
        """Whether the law has a flux linkage (a voltage coil needs one)."""
        return bool(self._core.has_flux)


@dataclass(frozen=True)
class EmPmLaw(_CoreLaw):
    """EM-PM hybrid magnet, seed 001 Eq 1: ``F = k (i + i_pm)² / (c + c_pm)²``.

    ``k = 2 A μ0 N²`` in the seed's notation. Valid for ``c + c_pm > 0``. For
    ``i < −i_pm`` the electromagnet overpowers the permanent magnet and the force rises
    again (the law is even in ``i + i_pm``). The flux linkage is that of the co-energy
    ``W′ = k (i + i_pm)² / (c + c_pm)``, ``ψ = 2 k (i + i_pm)/(c + c_pm) + L_σ i``. With a
    ``pole_width`` the law has the lateral correction of ``docs/magnetics.md`` (guidance
    from the same co-energy).

    Attributes
    ----------
    k : float
        Force constant [N·m²/A²] (> 0); reference conveyor 2.4639e-4.
    i_pm : float
        Permanent-magnet bias current [A]; reference 9.1.
    c_pm : float
        Permanent-magnet bias gap [m] (≥ 0); reference 2.4e-3.
    pole_width : float or None
        Pole width [m] of the lateral correction; default None (no guidance).
    leakage_inductance : float
        Gap-independent leakage inductance [H] (≥ 0); default 0.
    """

    k: float = 2.4639e-4
    i_pm: float = 9.1
    c_pm: float = 2.4e-3
    pole_width: float | None = None
    leakage_inductance: float = 0.0

    def __post_init__(self) -> None:
        positive("k", self.k, "N·m²/A²")
        finite("i_pm", self.i_pm, "A")
        non_negative("c_pm", self.c_pm, "m")
        if self.pole_width is not None:
            positive("pole_width", self.pole_width, "m")
        non_negative("leakage_inductance", self.leakage_inductance, "H")

    def equilibrium_current(self, force: float, gap: float) -> float:
        """Current [A] giving ``force`` [N] at ``gap`` [m] (the root with ``i > −i_pm``)."""
        if gap + self.c_pm <= 0.0:
            raise ValueError(
                f"gap = {gap} m is outside the law's range: must satisfy c + c_pm > 0 "
                f"(c_pm = {self.c_pm} m)"
            )
        return super().equilibrium_current(force, gap)

    def spec(self) -> dict:
        return {
            "type": "empm",
            "k": float(self.k),
            "i_pm": float(self.i_pm),
            "c_pm": float(self.c_pm),
            "pole_width": None if self.pole_width is None else float(self.pole_width),
            "leakage_inductance": float(self.leakage_inductance),
        }


@dataclass(frozen=True)
class LinearLaw(_CoreLaw):
    """Linearised law about ``(i0, c0)``: ``F = f0 − k_c (c − c0) + k_i (i − i0)``,
    guidance ``−k_y y``, flux linkage ``ψ = L0 (i − i0) − k_i (c − c0)`` (seed 000 Eqs 1–2).

    Seed 001 prints Eq 5 (and seed 000 Eq 1) as ``F = k_c Δc − k_i Δi + F0``; with their
    own (positive) ``k_c`` and ``k_i`` that would make the force grow with the gap, so the
    Taylor expansion is used instead. The flux term ``−k_i Δc`` is reciprocity
    (∂ψ/∂c = −∂F/∂i): it gives seed 000 Eq 2's back-EMF ``(k_c/k_i) ċ`` for the EMS law.

    Attributes
    ----------
    f0 : float
        Force at the operating point [N].
    k_c : float
        Gap stiffness −∂F/∂c [N/m].
    k_i : float
        Current gain ∂F/∂i [N/A].
    c0 : float
        Operating gap [m].
    i0 : float
        Operating current [A].
    inductance : float
        Inductance L0 [H] (≥ 0; a voltage coil needs > 0); default 0.
    lateral_stiffness : float
        Guidance stiffness k_y [N/m] (≥ 0); default 0.
    """

    f0: float
    k_c: float
    k_i: float
    c0: float
    i0: float
    inductance: float = 0.0
    lateral_stiffness: float = 0.0

    def __post_init__(self) -> None:
        for name, unit in (("f0", "N"), ("k_c", "N/m"), ("k_i", "N/A"), ("c0", "m"), ("i0", "A")):
            finite(name, getattr(self, name), unit)
        non_negative("inductance", self.inductance, "H")
        non_negative("lateral_stiffness", self.lateral_stiffness, "N/m")

    def spec(self) -> dict:
        return {
            "type": "linear",
            **{
                name: float(getattr(self, name))
                for name in ("f0", "k_c", "k_i", "c0", "i0", "inductance", "lateral_stiffness")
            },
        }


@dataclass(frozen=True)
class CurrentDriver:
    """First-order current driver (seed 001 Eqs 4, 7): ``di/dt = ω_c (i_ref − i)``.

    Attributes
    ----------
    cutoff : float
        Cut-off angular frequency ω_c [rad/s] (> 0); default 500.
    current_limit : float
        Command saturation ±i_max [A] (> 0); default 10.
    """

    cutoff: float = 500.0
    current_limit: float = 10.0

    def __post_init__(self) -> None:
        positive("driver_cutoff", self.cutoff, "rad/s")
        positive("current_limit", self.current_limit, "A")

    def spec(self) -> dict:
        return {
            "type": "current",
            "cutoff": float(self.cutoff),
            "current_limit": float(self.current_limit),
        }


@dataclass(frozen=True)
class VoltageCoil:
    """A voltage-driven coil behind a chopper (seed 000 Eq 2 in its nonlinear form):
    ``u = R i + dψ/dt`` with the flux linkage ψ of the magnet's force law, so the
    incremental inductance ∂ψ/∂i and the back-EMF of the segments' gap and lateral rates
    come from the law. The chopper clips the voltage to ±``supply_voltage`` and, at
    ``|i| ≥ current_limit``, applies no voltage beyond the one that holds the current
    (``R i`` plus the back-EMF).

    Attributes
    ----------
    resistance : float
        Coil resistance R [Ω] (> 0).
    supply_voltage : float
        Chopper supply (DC bus) voltage [V] (> 0).
    current_limit : float or None
        Current limit [A] (> 0); default None (none).
    current_loop_gain : float or None
        Inner current-loop gain [V/A] (> 0) when the controller commands a current (a PD):
        ``u = R i_ref + g (i_ref − i)``; default None (a state-feedback controller
        commands the voltage itself).
    """

    resistance: float
    supply_voltage: float
    current_limit: float | None = None
    current_loop_gain: float | None = None

    def __post_init__(self) -> None:
        positive("resistance", self.resistance, "Ω")
        positive("supply_voltage", self.supply_voltage, "V")
        if self.current_limit is not None:
            positive("current_limit", self.current_limit, "A")
        if self.current_loop_gain is not None:
            positive("current_loop_gain", self.current_loop_gain, "V/A")

    def spec(self) -> dict:
        def optional(v):
            return None if v is None else float(v)

        return {
            "type": "voltage",
            "resistance": float(self.resistance),
            "supply_voltage": float(self.supply_voltage),
            "current_limit": optional(self.current_limit),
            "current_loop_gain": optional(self.current_loop_gain),
        }


Coil = CurrentDriver | VoltageCoil


@dataclass(frozen=True)
class Sampling:
    """Digital timing of a controller: it samples its sensor at ``t = k·period``, computes
    its law, and holds the output (zero-order hold) — applied at once, or one sample later
    with ``delay`` (a one-sample computational delay). The gap it reads carries seeded
    white noise and is quantised. The integrators land on every sample instant.

    Modelling limits: the gap *rate* is read noise-free (a sensor with an analog rate
    output; a digital PD that differentiates noisy samples would add about ``k_d σ / T``
    of command noise), and quantisation without noise to dither it is not additive noise:
    at an exact trim the measured gap never changes, near one it can limit-cycle.

    Attributes
    ----------
    period : float
        Sample period T [s] (> 0); real levitation controllers run at 1–10 kHz.
    delay : bool
        One-sample computational delay; default False.
    noise_std : float
        Gap sensor noise standard deviation [m] (≥ 0); default 0.
    quantum : float
        Gap quantisation step [m] (≥ 0, 0: none); default 0.
    seed : int
        Noise seed (0 ≤ seed < 2⁶⁴); each magnet draws its own stream; default 0.
    """

    period: float
    delay: bool = False
    noise_std: float = 0.0
    quantum: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        positive("sample_period", self.period, "s")
        non_negative("noise_std", self.noise_std, "m")
        non_negative("quantum", self.quantum, "m")
        if not isinstance(self.delay, bool | np.bool_):
            raise TypeError(f"delay = {self.delay!r}: must be a bool")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int | np.integer):
            raise TypeError(f"seed = {self.seed!r}: must be an integer")
        if not 0 <= int(self.seed) < 2**64:
            raise InvalidParameterError(f"seed = {self.seed}: must be in [0, 2**64)")

    def spec(self) -> dict:
        return {
            "period": float(self.period),
            "delay": bool(self.delay),
            "noise_std": float(self.noise_std),
            "quantum": float(self.quantum),
            "seed": int(self.seed),
        }


def _check_timing(controller) -> None:
    """The fields every controller shares: reference, switch times, sampling."""
    if not isinstance(controller.reference, Reference):
        raise TypeError(f"reference = {controller.reference!r}: must be a maglev.control.Reference")
    finite("on_time", controller.on_time, "s")
    if controller.off_time is not None:
        finite("off_time", controller.off_time, "s")
    if controller.sampling is not None and not isinstance(controller.sampling, Sampling):
        raise TypeError(f"sampling = {controller.sampling!r}: must be a maglev.Sampling or None")


def _timing_spec(controller) -> dict:
    """The spec of the fields every controller shares (see :func:`_check_timing`)."""
    times, values = controller.reference.as_arrays()
    return {
        "on_time": float(controller.on_time),
        "off_time": None if controller.off_time is None else float(controller.off_time),
        "reference": {"times": times.tolist(), "values": values.tolist()},
        "sampling": None if controller.sampling is None else controller.sampling.spec(),
    }


@dataclass(frozen=True)
class PdController:
    """PD gap controller, a current command:
    ``i_ref = clip(i_bias + k_p (c − c_ref(t)) + k_d ċ, ±i_max)``.

    The derivative acts on the measured gap rate (no kick from reference ramps). While
    off (before ``on_time`` or from ``off_time``) the command is 0 A. Under a
    :class:`VoltageCoil` the coil's inner current loop follows the command.

    Attributes
    ----------
    k_p : float
        Proportional gain [A/m].
    k_d : float
        Derivative gain [A·s/m].
    i_bias : float
        Feed-forward (equilibrium) current [A].
    reference : Reference
        Gap reference c_ref(t) [m].
    on_time : float
        Switch-on time [s]; default 0.
    off_time : float or None
        Switch-off time [s]; default None (never).
    sampling : Sampling or None
        Digital timing; default None (continuous).
    """

    k_p: float
    k_d: float
    i_bias: float
    reference: Reference
    on_time: float = 0.0
    off_time: float | None = None
    sampling: Sampling | None = None

    def __post_init__(self) -> None:
        for name, unit in (("k_p", "A/m"), ("k_d", "A·s/m"), ("i_bias", "A")):
            finite(name, getattr(self, name), unit)
        _check_timing(self)

    def spec(self) -> dict:
        return {
            "type": "pd",
            "k_p": float(self.k_p),
            "k_d": float(self.k_d),
            "i_bias": float(self.i_bias),
            **_timing_spec(self),
        }


@dataclass(frozen=True)
class StateFeedbackController:
    """State feedback on gap, gap rate and current, a voltage command (for a
    :class:`VoltageCoil`): ``u = u_bias − k_gap (c − c_ref(t)) − k_gap_rate ċ −
    k_current (i − i_bias)``; 0 V while off. Design the gains with
    :func:`maglev.control.voltage_gains_lqr`.

    Attributes
    ----------
    k_gap : float
        Gain on the gap error [V/m].
    k_gap_rate : float
        Gain on the gap rate [V·s/m].
    k_current : float
        Gain on the current error [V/A].
    u_bias : float
        Bias voltage [V] (``R i_bias`` at equilibrium).
    i_bias : float
        Bias (equilibrium) current [A].
    reference : Reference
        Gap reference c_ref(t) [m].
    on_time : float
        Switch-on time [s]; default 0.
    off_time : float or None
        Switch-off time [s]; default None (never).
    sampling : Sampling or None
        Digital timing; default None (continuous).
    """

    k_gap: float
    k_gap_rate: float
    k_current: float
    u_bias: float
    i_bias: float
    reference: Reference
    on_time: float = 0.0
    off_time: float | None = None
    sampling: Sampling | None = None

    def __post_init__(self) -> None:
        for name, unit in (
            ("k_gap", "V/m"),
            ("k_gap_rate", "V·s/m"),
            ("k_current", "V/A"),
            ("u_bias", "V"),
            ("i_bias", "A"),
        ):
            finite(name, getattr(self, name), unit)
        _check_timing(self)

    def spec(self) -> dict:
        return {
            "type": "state_feedback",
            "k_gap": float(self.k_gap),
            "k_gap_rate": float(self.k_gap_rate),
            "k_current": float(self.k_current),
            "u_bias": float(self.u_bias),
            "i_bias": float(self.i_bias),
            **_timing_spec(self),
        }


Controller = PdController | StateFeedbackController
