"""Type stubs of the compiled core ``maglev._maglev`` (hand-written; keep in sync with
``src/python/``)."""

from typing import Any

import numpy as np
import numpy.typing as npt

__version__: str

class MaglevError(Exception):
    """Root of every error raised by maglev."""

class InvalidParameterError(MaglevError, ValueError):
    """A parameter is outside its allowed range; the message names it and the range."""

class ModelError(MaglevError, ValueError):
    """The model's structure is inconsistent: unknown reference, cycle, duplicate name."""

class InternalError(MaglevError):
    """A bug inside maglev's core (a caught Rust panic); please report it."""

class Model:
    """A validated, immutable model compiled from a JSON spec (see ``maglev.ModelBuilder``)."""

    @staticmethod
    def from_json(spec: str) -> Model:
        """Validates the spec and builds the model.

        Raises InvalidParameterError or ModelError naming the offending element."""

    @property
    def n_state(self) -> int:
        """Length of the state vector ``y = [q | v | x]``."""

    @property
    def state_names(self) -> list[str]:
        """Name of each state entry, e.g. ``conveyor.z``, ``front_left.current``."""

    @property
    def state_kinds(self) -> list[str]:
        """Kind of each state entry: ``length``, ``angle``, ``velocity``,
        ``angular_velocity``, ``current``, ``flux_linkage``, ``modal``, ``held`` (a sampled
        controller's held output, updated only at sample instants) or ``other``."""

    @property
    def force_table_provenance(self) -> list[str | None]:
        """Per magnet, its force table's provenance text, or None for an analytic law."""

    @property
    def sample_periods(self) -> list[float]:
        """Distinct sample periods [s] of the sampled controllers (empty: continuous)."""

    @property
    def body_names(self) -> list[str]: ...
    @property
    def magnet_names(self) -> list[str]: ...
    @property
    def stop_names(self) -> list[str]: ...
    @property
    def marker_names(self) -> list[str]: ...
    @property
    def element_names(self) -> list[str]: ...
    @property
    def joint_layout(self) -> list[dict[str, Any]]:
        """Per body: ``body``, ``type`` (free/fixed/prismatic/revolute/track), ``parent``,
        ``q_offset``, ``nq``, ``v_offset``, ``nv`` (offsets into q and v of the state). A free
        joint whose parent is a track frame carries absolute body-axes velocities."""
    @property
    def breakpoints(self) -> list[float]:
        """Times [s] where a controller switches, a reference has a corner, or a track frame
        crosses a section joint of the guideway."""

    def initial_state(self) -> npt.NDArray[np.float64]:
        """The initial state vector from the spec."""

    def derivative(
        self, t: float, y: npt.ArrayLike, mode_time: float | None = None
    ) -> npt.NDArray[np.float64]:
        """``dy/dt`` at time ``t`` [s]; controllers are on or off as at ``mode_time``
        (default ``t``)."""

    def simulate(
        self,
        *,
        t_end: float,
        dt: float,
        output_dt: float,
        method: str = "rk4",
        rtol: float = 1e-6,
        atol: float = 1e-9,
        max_step: float = 0.01,
        max_steps: int = 100_000_000,
        check_step: bool = True,
        y0: npt.ArrayLike | None = None,
    ) -> dict[str, Any]:
        """Runs over [0, t_end] [s] with the GIL released; returns the raw channel dict
        read by ``maglev.Result.from_raw``, with ``status`` = (kind, time [s], element,
        message) and ``diagnostics`` (the core's counters).

        Raises InvalidParameterError for a run that cannot be done as asked: an RK4 ``dt``
        beyond the stability bound of the fastest linear mode (unless ``check_step`` is
        False) or whose grid exceeds ``max_steps``, an output over 4 GiB. Polls for signals
        every 1024 steps: Ctrl-C raises KeyboardInterrupt."""

    def rk4_step_bound(
        self, y: npt.ArrayLike, t_end: float
    ) -> tuple[float, float, float, float] | None:
        """RK4's step bound from state ``y`` over [0, ``t_end``] [s]: ``(dt_max [s], real
        and imaginary parts [1/s] of the fastest linear mode, time of its phase [s])``, or
        None if no Jacobian could be formed."""

    @property
    def spec(self) -> str:
        """The JSON description the model was built from (``Model.from_json(spec)``
        rebuilds it; models pickle by it)."""

    def __reduce__(self) -> tuple[Any, tuple[str]]: ...

class Alignment:
    """A guideway alignment compiled from the spec's ``"guideway"`` JSON object (see
    ``maglev.guideway.Alignment``): tangents, clothoids and arcs with their cant along the
    track coordinate ``s`` [m]; ``κ > 0`` turns left, positive cant raises the left side."""

    @staticmethod
    def from_json(spec: str) -> Alignment:
        """Validates the ``"guideway"`` object (``start_position`` [m], ``start_heading``
        [rad], ``sections``) and builds the alignment.

        Raises InvalidParameterError naming e.g. ``sections[1].length``."""

    @property
    def length(self) -> float:
        """Total length [m]; ``s`` runs over [0, length]."""

    @property
    def section_starts(self) -> list[float]:
        """Track coordinate [m] of the start of each section (the first is 0)."""

    def evaluate(self, s: npt.NDArray[np.float64]) -> dict[str, npt.NDArray[np.float64]]:
        """The alignment at each ``s`` [m]: keys ``x``, ``y`` [m], ``heading`` [rad],
        ``curvature`` [1/m], ``curvature_rate`` [1/m²], ``cant`` [rad], ``cant_rate``
        [rad/m], each of shape (n,).

        Raises InvalidParameterError for any ``s`` outside [0, length] or NaN (naming the
        index)."""

    def track_frame(
        self, s: npt.NDArray[np.float64]
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """Track frames at each ``s`` [m]: origins (n, 3) [m] on the centre line and
        rotations (n, 3, 3) track → world, ``Rz(ψ)·Rx(φ)``."""

class ForceLawCore:
    """A force law built by the core from its JSON spec (``{"type": "empm" | "linear" |
    "table", …}``); the implementation the time loop runs."""

    def __init__(self, spec: str) -> None:
        """Raises InvalidParameterError naming the offending coefficient or table entry."""

    def evaluate(
        self,
        current: npt.NDArray[np.float64],
        gap: npt.NDArray[np.float64],
        lateral: npt.NDArray[np.float64],
    ) -> dict[str, npt.NDArray[Any]]:
        """Equal-length arrays of current [A], gap [m], lateral offset [m] → ``lift``,
        ``guidance`` [N], ``flux_linkage`` [Wb], their partials ``*_d_current``,
        ``*_d_gap``, ``*_d_lateral``, and ``clamped`` (uint8 bits: 1 current, 2 gap,
        4 lateral)."""

    def equilibrium_current(self, force: float, gap: float) -> float | None:
        """Current [A] giving ``force`` [N] at ``gap`` [m], or None."""

    @property
    def has_flux(self) -> bool: ...
    @property
    def has_lateral(self) -> bool: ...

class ProfileCore:
    """A rail profile on the uniform grid ``s0 + i·spacing`` [m], the core's C2 not-a-knot
    spline (what a rail's ``vertical_profile``/``lateral_profile`` is in a model)."""

    def __init__(self, s0: float, spacing: float, values: list[float]) -> None: ...
    def evaluate(
        self, s: npt.NDArray[np.float64]
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """Value [m] and slope [m/m] at each ``s`` [m]; InvalidParameterError off the grid."""
