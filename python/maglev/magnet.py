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
import numbers
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from maglev._maglev import ForceLawCore, InvalidParameterError
from maglev._validate import finite, flag, non_negative, positive, refuse, seed
from maglev.control import Reference

# Physical ranges of the parts' fields (stated in each class's docstring).
_MAX_CURRENT = 1.0e5  # A
_MAX_GAP = 1.0  # m
_MAX_FORCE = 1.0e9  # N
_MAX_STIFFNESS = 1.0e12  # N/m
_MAX_INDUCTANCE = 1.0e3  # H
_MAX_TIME = 1.0e9  # s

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
        Force constant [N·m²/A²], within (0, 1e3]; default 2.4639e-4 (reference conveyor).
    i_pm : float
        Permanent-magnet bias current [A], within ±1e5; default 9.1.
    c_pm : float
        Permanent-magnet bias gap [m], within [0, 1]; default 2.4e-3.
    pole_width : float or None
        Pole width [m] of the lateral correction, within (0, 10]; default None (no
        guidance).
    leakage_inductance : float
        Gap-independent leakage inductance [H], within [0, 1e3]; default 0.
    """

    k: float = 2.4639e-4
    i_pm: float = 9.1
    c_pm: float = 2.4e-3
    pole_width: float | None = None
    leakage_inductance: float = 0.0

    def __post_init__(self) -> None:
        positive("k", self.k, "N·m²/A²", high=1.0e3)
        finite("i_pm", self.i_pm, "A", magnitude=_MAX_CURRENT)
        non_negative("c_pm", self.c_pm, "m", high=_MAX_GAP)
        if self.pole_width is not None:
            positive("pole_width", self.pole_width, "m", high=10.0)
        non_negative("leakage_inductance", self.leakage_inductance, "H", high=_MAX_INDUCTANCE)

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
        Force at the operating point [N], within ±1e9.
    k_c : float
        Gap stiffness −∂F/∂c [N/m], within ±1e12.
    k_i : float
        Current gain ∂F/∂i [N/A], within ±1e9.
    c0 : float
        Operating gap [m], within ±1.
    i0 : float
        Operating current [A], within ±1e5.
    inductance : float
        Inductance L0 [H], within [0, 1e3] (a voltage coil needs > 0); default 0.
    lateral_stiffness : float
        Guidance stiffness k_y [N/m], within [0, 1e12]; default 0.
    pole_width : float or None
        Pole width w [m], within (0, 1], for seed 000's U-core guidance (Eqs 3–4 in their
        consistent form) on the linear lift F instead of ``lateral_stiffness``: lift
        ``F [1 − (2y/(πw)) atan(y/c)]``, guidance ``−F (2c/(πw)) atan(y/c)`` (odd in y,
        stiffness 2F/(πw) at y = 0; seed 000's printed Eq 4 has a guidance force at y = 0).
        The flux linkage stays linear. Default None (guidance ``−k_y y``).
    """

    f0: float
    k_c: float
    k_i: float
    c0: float
    i0: float
    inductance: float = 0.0
    lateral_stiffness: float = 0.0
    pole_width: float | None = None

    def __post_init__(self) -> None:
        for name, unit, high in (
            ("f0", "N", _MAX_FORCE),
            ("k_c", "N/m", _MAX_STIFFNESS),
            ("k_i", "N/A", _MAX_FORCE),
            ("c0", "m", _MAX_GAP),
            ("i0", "A", _MAX_CURRENT),
        ):
            finite(name, getattr(self, name), unit, magnitude=high)
        non_negative("inductance", self.inductance, "H", high=_MAX_INDUCTANCE)
        non_negative("lateral_stiffness", self.lateral_stiffness, "N/m", high=_MAX_STIFFNESS)
        if self.pole_width is not None:
            positive("pole_width", self.pole_width, "m", high=1.0)
            if self.lateral_stiffness != 0.0:
                raise InvalidParameterError(
                    f"lateral_stiffness = {self.lateral_stiffness!r}: must be 0 with a "
                    "pole_width (the U-core guidance replaces the linear one) [N/m]"
                )

    def spec(self) -> dict:
        out = {
            "type": "linear",
            **{
                name: float(getattr(self, name))
                for name in ("f0", "k_c", "k_i", "c0", "i0", "inductance", "lateral_stiffness")
            },
        }
        if self.pole_width is not None:
            out["pole_width"] = float(self.pole_width)
        return out


@dataclass(frozen=True)
class CurrentDriver:
    """First-order current driver (seed 001 Eqs 4, 7): ``di/dt = ω_c (i_ref − i)``.

    Attributes
    ----------
    cutoff : float
        Cut-off angular frequency ω_c [rad/s], within (0, 1e7]; default 500.
    current_limit : float
        Command saturation ±i_max [A], within (0, 1e5]; default 10.
    """

    cutoff: float = 500.0
    current_limit: float = 10.0

    def __post_init__(self) -> None:
        positive("driver_cutoff", self.cutoff, "rad/s", high=1.0e7)
        positive("current_limit", self.current_limit, "A", high=_MAX_CURRENT)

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
        Coil resistance R [Ω], within (0, 1e6].
    supply_voltage : float
        Chopper supply (DC bus) voltage [V], within (0, 1e6].
    current_limit : float or None
        Current limit [A], within (0, 1e5]; default None (none).
    current_loop_gain : float or None
        Inner current-loop gain [V/A], within (0, 1e9], when the controller commands a
        current (a PD):
        ``u = R i_ref + g (i_ref − i)``; default None (a state-feedback controller
        commands the voltage itself).
    """

    resistance: float
    supply_voltage: float
    current_limit: float | None = None
    current_loop_gain: float | None = None

    def __post_init__(self) -> None:
        positive("resistance", self.resistance, "Ω", high=1.0e6)
        positive("supply_voltage", self.supply_voltage, "V", high=1.0e6)
        if self.current_limit is not None:
            positive("current_limit", self.current_limit, "A", high=_MAX_CURRENT)
        if self.current_loop_gain is not None:
            positive("current_loop_gain", self.current_loop_gain, "V/A", high=1.0e9)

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
        Sample period T [s] (> 0; a run refuses one longer than itself); real levitation
        controllers run at 1–10 kHz.
    delay : bool
        One-sample computational delay (a bool); default False.
    noise_std : float
        Gap sensor noise standard deviation [m], within [0, 1]; default 0.
    quantum : float
        Gap quantisation step [m], within [0, 1] (0: none); default 0.
    seed : int or None
        Noise seed (0 ≤ seed < 2⁶⁴); each magnet draws its own stream; default 0. None
        draws a fresh seed, stored in this field (so the model's spec records it).
    """

    period: float
    delay: bool = False
    noise_std: float = 0.0
    quantum: float = 0.0
    seed: int | None = 0

    def __post_init__(self) -> None:
        positive("sample_period", self.period, "s")  # the run checks it against t_end
        non_negative("noise_std", self.noise_std, "m", high=_MAX_GAP)
        non_negative("quantum", self.quantum, "m", high=_MAX_GAP)
        flag("delay", self.delay)
        if self.seed is not None:
            if isinstance(self.seed, bool) or not isinstance(self.seed, numbers.Integral):
                raise refuse("seed", self.seed, "an integer or None", wrong_type=True)
            if not 0 <= int(self.seed) < 2**64:
                raise InvalidParameterError(f"seed = {self.seed}: must be in [0, 2**64)")
        object.__setattr__(self, "seed", seed("seed", self.seed))

    def spec(self) -> dict:
        return {
            "period": float(self.period),
            "delay": bool(self.delay),
            "noise_std": float(self.noise_std),
            "quantum": float(self.quantum),
            "seed": int(self.seed),
        }


def _reference(value) -> Reference:
    """A controller's reference: a :class:`Reference`, or a real number [m] for a constant
    gap (within (0, 1] m)."""
    if isinstance(value, Reference):
        return value
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        gap = positive("reference", value, "m", high=_MAX_GAP)
        return Reference((0.0,), (gap,))
    raise TypeError(
        f"reference = {value!r}: must be a maglev.control.Reference or a constant gap [m]"
    )


def _check_timing(controller) -> None:
    """The fields every controller shares: reference (a float becomes a constant
    reference), switch times (within ±1e9 s), sampling."""
    object.__setattr__(controller, "reference", _reference(controller.reference))
    finite("on_time", controller.on_time, "s", magnitude=_MAX_TIME)
    if controller.off_time is not None:  # the core checks off_time > on_time, by path
        finite("off_time", controller.off_time, "s", magnitude=_MAX_TIME)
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
        Proportional gain [A/m], within ±1e12.
    k_d : float
        Derivative gain [A·s/m], within ±1e12.
    i_bias : float
        Feed-forward (equilibrium) current [A], within ±1e5.
    reference : Reference or float
        Gap reference c_ref(t) [m]; a number is a constant gap [m], within (0, 1].
    on_time : float
        Switch-on time [s], within ±1e9; default 0.
    off_time : float or None
        Switch-off time [s], > ``on_time``; default None (never).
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
        for name, unit, high in (
            ("k_p", "A/m", _MAX_STIFFNESS),
            ("k_d", "A·s/m", _MAX_STIFFNESS),
            ("i_bias", "A", _MAX_CURRENT),
        ):
            finite(name, getattr(self, name), unit, magnitude=high)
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
        Gain on the gap error [V/m], within ±1e12.
    k_gap_rate : float
        Gain on the gap rate [V·s/m], within ±1e12.
    k_current : float
        Gain on the current error [V/A], within ±1e12.
    u_bias : float
        Bias voltage [V] (``R i_bias`` at equilibrium), within ±1e6.
    i_bias : float
        Bias (equilibrium) current [A], within ±1e5.
    reference : Reference or float
        Gap reference c_ref(t) [m]; a number is a constant gap [m], within (0, 1].
    on_time : float
        Switch-on time [s], within ±1e9; default 0.
    off_time : float or None
        Switch-off time [s], > ``on_time``; default None (never).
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
        for name, unit, high in (
            ("k_gap", "V/m", _MAX_STIFFNESS),
            ("k_gap_rate", "V·s/m", _MAX_STIFFNESS),
            ("k_current", "V/A", _MAX_STIFFNESS),
            ("u_bias", "V", 1.0e6),
            ("i_bias", "A", _MAX_CURRENT),
        ):
            finite(name, getattr(self, name), unit, magnitude=high)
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
