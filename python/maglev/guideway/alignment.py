"""Horizontal alignment of a curved guideway: tangents, clothoids and arcs with their cant.

The classes here describe the guideway's plan geometry and cant in Python and write the
``"guideway"`` object of the model spec; the Rust core (``maglev._maglev.Alignment``)
evaluates it, inside the time loop and for :meth:`Alignment.evaluate`.

Geometry and signs (the core's, see ``src/guideway/alignment.rs``):

- The alignment is a plane curve in the world x–y plane (z up), parametrised by its arc
  length ``s`` [m], ``0 ≤ s ≤ length``. Sections are joined with continuous position and
  heading; curvature and cant may step at a joint (a well-designed curve puts a clothoid
  between a tangent and an arc, as :func:`curve` does).
- Heading ``ψ`` [rad] from world x towards world y, not wrapped. Curvature ``κ = dψ/ds``
  [1/m]; ``κ > 0`` turns **left**.
- Cant ``φ`` [rad]: the right-handed rotation of the track cross-section about the tangent;
  **positive φ raises the left side**. A left curve (``κ > 0``) is therefore banked with
  **negative** cant; :func:`balancing_cant` gives ``φ = −atan(κ v²/g)``.
- Track frame at ``s``: origin ``c(s) = (x, y, 0)``, rotation ``R = Rz(ψ)·Rx(φ)`` (track →
  world) with columns x along the tangent, y to the left and z up, both canted.

Example — the seed-000 curve (370 m tangent, 60 m clothoids, R = 800 m, 80 km/h)::

    from maglev.guideway import curve
    a = curve(800.0, 60.0, 200.0, speed=80 / 3.6, lead_in=370.0)
    a.length, a.section_starts
    a.evaluate([0.0, 400.0, 500.0])      # DataFrame: s, x, y, heading, curvature, ...
"""

from __future__ import annotations

import json
import math
import numbers
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from maglev import _maglev
from maglev._maglev import InvalidParameterError
from maglev._validate import bounded, choice, finite, finite_array, non_negative, positive, refuse

if TYPE_CHECKING:
    import pandas as pd

DEFAULT_GRAVITY = 9.80665
"""Standard gravity [m/s²], the default ``gravity`` of :func:`balancing_cant` and :func:`curve`."""

MAX_CLOTHOID_TURN = 100.0
"""Largest ``max(|curvature_start|, |curvature_end|) · length`` [rad] of a clothoid (the
core's bound on the cost of one evaluation; about 16 turns, far beyond any track)."""

MAX_LENGTH = 1.0e5
"""Longest alignment [m] (100 km): the core keeps a centre-line sample every metre (for
projecting points that have no track frame), so its cost grows with the length."""

MIN_SECTION_LENGTH = 1.0e-6
"""Shortest section [m] (the core's ``MIN_SECTION_LENGTH``): below it a curvature or cant rate
over the section has no meaning."""

_HALF_PI = 0.5 * math.pi

EVALUATE_COLUMNS = (
    "s",
    "x",
    "y",
    "heading",
    "curvature",
    "curvature_rate",
    "cant",
    "cant_rate",
)
"""Columns of :meth:`Alignment.evaluate`: ``s``, ``x``, ``y`` [m], ``heading`` [rad],
``curvature`` [1/m], ``curvature_rate`` [1/m²], ``cant`` [rad], ``cant_rate`` [rad/m]."""


# ---- checks ---------------------------------------------------------------------------------
def _length(name: str, value) -> float:
    return bounded(name, value, "m", MIN_SECTION_LENGTH, MAX_LENGTH)


def _curvature(name: str, value) -> float:
    return finite(name, value, "1/m")


def _cant(name: str, value) -> float:
    v = finite(name, value, "rad")
    if not abs(v) < _HALF_PI:
        raise InvalidParameterError(f"{name} = {v}: must be finite and within (−π/2, π/2) rad")
    return v


def _set(obj, attr: str, value) -> None:
    object.__setattr__(obj, attr, value)


# ---- sections -------------------------------------------------------------------------------
@dataclass(frozen=True)
class Tangent:
    """A straight section (curvature 0) with constant cant.

    Attributes
    ----------
    length : float
        Length along the track [m], finite, > 0 and <= 1e5.
    cant : float
        Cant [rad], constant along the section, within (−π/2, π/2); positive raises the
        left side. Default 0.
    """

    length: float
    cant: float = 0.0

    def __post_init__(self) -> None:
        _set(self, "length", _length("Tangent.length", self.length))
        _set(self, "cant", _cant("Tangent.cant", self.cant))

    def spec(self) -> dict:
        """The section as the core's JSON dict ``{"type": "tangent", "length", "cant"}``."""
        return {"type": "tangent", "length": self.length, "cant": self.cant}


@dataclass(frozen=True)
class Clothoid:
    """A transition curve (Euler spiral): curvature and cant both linear in ``s``.

    Attributes
    ----------
    length : float
        Length along the track [m], finite, > 0 and <= 1e5.
    curvature_start, curvature_end : float
        Curvature at the start and at the end [1/m], signed (positive turns left), finite;
        ``max(|curvature_start|, |curvature_end|) · length`` must not exceed
        :data:`MAX_CLOTHOID_TURN` rad.
    cant_start, cant_end : float
        Cant at the start and at the end [rad], within (−π/2, π/2); positive raises the
        left side. Default 0 each.
    """

    length: float
    curvature_start: float
    curvature_end: float
    cant_start: float = 0.0
    cant_end: float = 0.0

    def __post_init__(self) -> None:
        _set(self, "length", _length("Clothoid.length", self.length))
        for attr in ("curvature_start", "curvature_end"):
            _set(self, attr, _curvature(f"Clothoid.{attr}", getattr(self, attr)))
        turn = self.length * max(abs(self.curvature_start), abs(self.curvature_end))
        if turn > MAX_CLOTHOID_TURN:
            raise InvalidParameterError(
                f"Clothoid.curvature_end = {self.curvature_end} 1/m: must be such that "
                f"max(|curvature_start|, |curvature_end|) · length <= {MAX_CLOTHOID_TURN} rad "
                f"(it is {turn} rad)"
            )
        for attr in ("cant_start", "cant_end"):
            _set(self, attr, _cant(f"Clothoid.{attr}", getattr(self, attr)))

    def spec(self) -> dict:
        """The section as the core's JSON dict ``{"type": "clothoid", "length",
        "curvature_start", "curvature_end", "cant_start", "cant_end"}``."""
        return {
            "type": "clothoid",
            "length": self.length,
            "curvature_start": self.curvature_start,
            "curvature_end": self.curvature_end,
            "cant_start": self.cant_start,
            "cant_end": self.cant_end,
        }


@dataclass(frozen=True)
class Arc:
    """A circular arc of constant curvature ``1/R`` and constant cant.

    Attributes
    ----------
    length : float
        Length along the track [m], finite, > 0 and <= 1e5.
    curvature : float
        Curvature ``±1/R`` [1/m], signed (positive turns left), finite; 0 is a straight line.
    cant : float
        Cant [rad], constant along the section, within (−π/2, π/2); positive raises the
        left side. Default 0.
    """

    length: float
    curvature: float
    cant: float = 0.0

    def __post_init__(self) -> None:
        _set(self, "length", _length("Arc.length", self.length))
        _set(self, "curvature", _curvature("Arc.curvature", self.curvature))
        _set(self, "cant", _cant("Arc.cant", self.cant))

    def spec(self) -> dict:
        """The section as the core's JSON dict ``{"type": "arc", "length", "curvature",
        "cant"}``."""
        return {
            "type": "arc",
            "length": self.length,
            "curvature": self.curvature,
            "cant": self.cant,
        }


Section = Tangent | Clothoid | Arc
"""Any section of an :class:`Alignment`."""


# ---- alignment ------------------------------------------------------------------------------
@dataclass(frozen=True)
class Alignment:
    """A guideway alignment: a chain of sections from a start point and heading.

    Assign it to :attr:`maglev.ModelBuilder.guideway` to run a model on it (with a
    :class:`maglev.model.TrackFrame` and :class:`maglev.model.TrackRail` s). Evaluation
    (:meth:`evaluate`, :meth:`track_frame`, :meth:`plot`) uses the compiled core, built
    once on first use.

    Attributes
    ----------
    sections : sequence of Tangent, Clothoid, Arc
        At least one section, in order along the track (stored as a tuple); together at
        most :data:`MAX_LENGTH` = 1e5 m long.
    start_position : 2 floats
        World ``(x, y)`` of ``s = 0`` [m]; default (0, 0).
    start_heading : float
        Heading at ``s = 0`` [rad], from world x towards world y; default 0.
    """

    sections: tuple[Section, ...]
    start_position: tuple[float, float] = (0.0, 0.0)
    start_heading: float = 0.0
    _compiled: Any = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if isinstance(self.sections, Tangent | Clothoid | Arc):
            raise InvalidParameterError(
                "Alignment.sections: must be a sequence of Tangent, Clothoid or Arc sections, "
                f"got a single {type(self.sections).__name__} (wrap it in a list)"
            )
        try:
            sections = tuple(self.sections)
        except TypeError:
            raise InvalidParameterError(
                f"Alignment.sections = {self.sections!r}: must be a sequence of Tangent, "
                "Clothoid or Arc sections"
            ) from None
        if not sections:
            raise InvalidParameterError("Alignment.sections = []: must hold at least one section")
        for k, sec in enumerate(sections):
            if not isinstance(sec, Tangent | Clothoid | Arc):
                raise InvalidParameterError(
                    f"Alignment.sections[{k}]: must be a Tangent, Clothoid or Arc, "
                    f"got {type(sec).__name__}"
                )
        _set(self, "sections", sections)
        try:
            position = list(self.start_position)
        except TypeError:
            position = None
        if position is None or len(position) != 2:
            raise InvalidParameterError(
                f"Alignment.start_position = {self.start_position!r}: must be 2 real numbers "
                "(x, y) [m]"
            )
        _set(
            self,
            "start_position",
            tuple(finite(f"Alignment.start_position[{k}]", v, "m") for k, v in enumerate(position)),
        )
        _set(self, "start_heading", finite("Alignment.start_heading", self.start_heading, "rad"))
        total = math.fsum(sec.length for sec in sections)
        if total > MAX_LENGTH:
            raise InvalidParameterError(
                f"Alignment.sections: total length = {total:g} m: must be <= {MAX_LENGTH:g} m "
                "(the core samples the centre line every metre)"
            )

    # pickling (e.g. to worker processes) drops the compiled core object; it is rebuilt lazily
    def __getstate__(self) -> dict:
        state = dict(self.__dict__)
        state["_compiled"] = None
        return state

    def __setstate__(self, state: dict) -> None:
        for key, value in state.items():
            _set(self, key, value)

    @property
    def length(self) -> float:
        """Total length [m]: the sum of the section lengths; ``s`` runs over [0, length]."""
        return float(math.fsum(sec.length for sec in self.sections))

    @property
    def section_starts(self) -> list[float]:
        """Track coordinate [m] of the start of each section (the first is 0)."""
        starts = [0.0]
        for sec in self.sections[:-1]:
            starts.append(starts[-1] + sec.length)
        return starts

    def spec(self) -> dict:
        """The alignment as the model spec's ``"guideway"`` dict: ``start_position`` [m],
        ``start_heading`` [rad] and ``sections`` (each section's :meth:`spec`)."""
        return {
            "start_position": [float(c) for c in self.start_position],
            "start_heading": float(self.start_heading),
            "sections": [sec.spec() for sec in self.sections],
        }

    def to_json(self) -> str:
        """:meth:`spec` as JSON (what the core's ``Alignment.from_json`` reads)."""
        return json.dumps(self.spec())

    @classmethod
    def from_spec(cls, spec: dict) -> Alignment:
        """The alignment from a ``"guideway"`` dict (the inverse of :meth:`spec`); omitted
        cants, start position and heading take their defaults."""
        kinds = {"tangent": Tangent, "clothoid": Clothoid, "arc": Arc}
        sections = []
        for k, sec in enumerate(spec.get("sections", [])):
            params = dict(sec)
            kind = params.pop("type", None)
            if kind not in kinds:
                raise InvalidParameterError(
                    f"sections[{k}].type = {kind!r}: must be one of {sorted(kinds)}"
                )
            try:
                sections.append(kinds[kind](**params))
            except TypeError as exc:
                raise InvalidParameterError(f"sections[{k}]: {exc}") from None
        return cls(
            sections,
            tuple(spec.get("start_position", (0.0, 0.0))),
            spec.get("start_heading", 0.0),
        )

    @classmethod
    def from_json(cls, text: str) -> Alignment:
        """The alignment from its JSON (the inverse of :meth:`to_json`)."""
        return cls.from_spec(json.loads(text))

    def compiled(self):
        """The core's ``maglev._maglev.Alignment`` for this alignment (built on first use
        and cached)."""
        if self._compiled is None:
            _set(self, "_compiled", _maglev.Alignment.from_json(self.to_json()))
        return self._compiled

    @staticmethod
    def _coordinates(s) -> np.ndarray:
        arr = np.atleast_1d(np.asarray(s, dtype=float))
        if arr.ndim != 1:
            raise InvalidParameterError(
                f"s: must be a number or a 1-D array of track coordinates [m], got shape "
                f"{arr.shape}"
            )
        return np.ascontiguousarray(arr)

    def evaluate(self, s) -> pd.DataFrame:
        """The alignment at track coordinates ``s``.

        Parameters
        ----------
        s : float or 1-D array_like
            Track coordinates [m], each within [0, :attr:`length`]. At a joint the later
            section's one-sided values (curvature, rates, a stepping cant) are returned.

        Returns
        -------
        pandas.DataFrame
            One row per ``s``, columns :data:`EVALUATE_COLUMNS`: ``s``, ``x``, ``y`` [m]
            (world plane), ``heading`` [rad], ``curvature`` [1/m], ``curvature_rate``
            [1/m²], ``cant`` [rad], ``cant_rate`` [rad/m].

        Raises
        ------
        maglev.InvalidParameterError
            For any ``s`` outside [0, length] or NaN (naming its index).
        """
        arr = self._coordinates(s)
        raw = self.compiled().evaluate(arr)
        data = {"s": arr}
        for key in EVALUATE_COLUMNS[1:]:
            data[key] = np.asarray(raw[key], dtype=float)
        import pandas as pd  # here, not at the top: slow to import

        return pd.DataFrame(data, columns=list(EVALUATE_COLUMNS))

    def track_frame(self, s) -> tuple[np.ndarray, np.ndarray]:
        """The track frames at ``s``.

        Parameters
        ----------
        s : float or 1-D array_like
            Track coordinates [m], each within [0, :attr:`length`].

        Returns
        -------
        origins : (n, 3) ndarray
            Frame origins ``(x, y, 0)`` on the centre line, world coordinates [m].
        rotations : (n, 3, 3) ndarray
            Rotations track → world, ``Rz(ψ)·Rx(φ)``: columns along the tangent, to the left
            and up, the last two canted by ``φ``. A point at lateral ``d`` and height ``h``
            [m] in the track cross-section is at ``origin + rotation @ (0, d, h)``.
        """
        origins, rotations = self.compiled().track_frame(self._coordinates(s))
        return np.asarray(origins, dtype=float), np.asarray(rotations, dtype=float)

    def plot(self, ax=None, *, points_per_section: int = 200):
        """Plan view (world x–y) of the centre line with the section joints marked.

        Parameters
        ----------
        ax : matplotlib Axes or None
            Axes to draw into; default None (a new figure).
        points_per_section : int
            Samples per section (evenly spaced in ``s``); default 200.

        Returns
        -------
        matplotlib.axes.Axes
            The axes (x and y in m, equal aspect).
        """
        if ax is None:
            # A Figure, not pyplot: no global state or GUI backend (as maglev.plot).
            from matplotlib.figure import Figure

            ax = Figure().subplots()
        n = max(int(points_per_section), 2)
        starts = self.section_starts
        s = np.concatenate(
            [
                np.linspace(start, start + sec.length, n)
                for start, sec in zip(starts, self.sections, strict=True)
            ]
        )
        s = np.clip(s, 0.0, self.length)
        line = self.evaluate(s)
        ax.plot(line["x"], line["y"], "-", label="centre line")
        joints = self.evaluate(np.clip([*starts, self.length], 0.0, self.length))
        ax.plot(joints["x"], joints["y"], "o", label="section joints")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_aspect("equal", adjustable="datalim")
        ax.legend()
        return ax


# ---- helpers --------------------------------------------------------------------------------
MAX_BALANCING_SPEED = 1.0e3
"""Largest |speed| [m/s] of :func:`balancing_cant` (3600 km/h; as :func:`curve`'s ``speed``)."""

GRAVITY_RANGE = (0.1, 100.0)
"""Accepted ``gravity`` [m/s²] of :func:`balancing_cant` and :func:`curve`: from small moons to
ten times the Earth's."""


def _real_or_array(name: str, value, unit: str, magnitude: float | None = None):
    """``value`` as a float (a real number, NumPy scalar or 0-d array) or a float ndarray (a
    sequence or array), finite and within ±``magnitude``; anything else (strings, None,
    complex, ragged lists …) is refused naming ``name``."""
    try:
        ndim = np.ndim(value)
    except (TypeError, ValueError):  # a ragged nested list
        raise refuse(name, value, "a real number or an array of real numbers", unit) from None
    if ndim == 0:
        if isinstance(value, np.ndarray):
            value = value[()]
        return bounded(name, value, unit, magnitude=magnitude)
    raw = np.asarray(value)
    if raw.dtype.kind not in "iuf" and not (
        raw.dtype.kind == "O"
        and all(isinstance(x, numbers.Real) and not isinstance(x, bool) for x in raw.flat)
    ):
        raise refuse(name, value, "real numbers", unit, wrong_type=True)
    if magnitude is None:
        return finite_array(name, raw, unit)
    return finite_array(name, raw, unit, low=-magnitude, high=magnitude)


def balancing_cant(curvature, speed, gravity: float = DEFAULT_GRAVITY):
    """The cant at which a vehicle at ``speed`` on a curve of ``curvature`` feels no lateral
    acceleration in the track plane: ``φ = −atan(κ v² / g)``.

    Parameters
    ----------
    curvature : float or array_like
        Curvature ``κ`` [1/m], signed (positive turns left), finite. Where ``κ v²/g``
        exceeds the float range (``|κ|`` beyond about 1e301 1/m) the cant is ±π/2, its limit.
    speed : float or array_like
        Speed ``v`` [m/s], finite and within ±1e3 (:data:`MAX_BALANCING_SPEED`); its sign
        does not matter. Broadcasts with ``curvature``.
    gravity : float
        Gravitational acceleration ``g`` [m/s²], within [0.1, 100] (:data:`GRAVITY_RANGE`);
        default 9.80665.

    Returns
    -------
    float or ndarray
        Cant ``φ`` [rad]: negative for a left curve (positive φ raises the left side); a
        float if both ``curvature`` and ``speed`` are scalars, else an array of their
        broadcast shape.
    """
    g = bounded("gravity", gravity, "m/s²", *GRAVITY_RANGE)
    k = _real_or_array("curvature", curvature, "1/m")
    v = _real_or_array("speed", speed, "m/s", magnitude=MAX_BALANCING_SPEED)
    q = v * v / g  # |q| <= 1e7 s²/m
    if isinstance(k, float) and isinstance(q, float):
        return -math.atan(k * q)  # a Python float product saturates to ±inf silently
    try:
        shape = np.broadcast_shapes(np.shape(k), np.shape(q))
    except ValueError:
        raise refuse(
            "speed",
            speed,
            f"a scalar or an array that broadcasts with curvature's shape {np.shape(k)} [m/s]",
        ) from None
    kq = np.empty(shape)
    # only |κ| > 1.8e308 / 1e7 can overflow: the product is then ±inf and its atan ±π/2
    with np.errstate(over="ignore"):
        np.multiply(k, q, out=kq)
    return -np.arctan(kq)


def curve(
    radius: float,
    transition_length: float,
    arc_length: float,
    *,
    direction: str = "left",
    cant: float | None = None,
    speed: float | None = None,
    lead_in: float = 0.0,
    lead_out: float = 0.0,
    gravity: float = DEFAULT_GRAVITY,
) -> Alignment:
    """A complete curve: [tangent] → clothoid → arc → clothoid → [tangent].

    The entry clothoid ramps the curvature from 0 to ``±1/radius`` and the cant from 0 to
    ``cant``; the arc holds both; the exit clothoid ramps them back to 0. Optional tangents
    (cant 0) lead in and out. The alignment starts at (0, 0) heading 0 (along world x).

    Parameters
    ----------
    radius : float
        Radius of the arc ``R`` [m], finite and > 0.
    transition_length : float
        Length of each clothoid [m], ≥ 0; 0 leaves out the transitions (curvature and cant
        then step at the arc's ends).
    arc_length : float
        Length of the arc [m], ≥ 0; 0 joins the two clothoids directly. ``transition_length``
        and ``arc_length`` must not both be 0.
    direction : {"left", "right"}
        Turning direction: ``"left"`` gives ``κ = +1/R``, ``"right"`` ``κ = −1/R``; default
        ``"left"``.
    cant : float or None
        Cant on the arc [rad], signed as everywhere in maglev (positive raises the left
        side: a left curve is normally banked with a **negative** cant), within
        (−π/2, π/2). Default None: the balancing cant :func:`balancing_cant` at ``speed``
        if that is given, else 0. Give ``cant`` or ``speed``, not both.
    speed : float or None
        Design speed [m/s], within [0, 1e3], for the default cant; default None.
    lead_in, lead_out : float
        Lengths of the straight tangents before and after the curve [m], ≥ 0; default 0
        (none). The whole curve must be at most :data:`MAX_LENGTH` = 1e5 m long, and each
        clothoid turn at most :data:`MAX_CLOTHOID_TURN` rad (``transition_length/radius``).
    gravity : float
        Gravitational acceleration [m/s²] for the balancing cant, within [0.1, 100]
        (:data:`GRAVITY_RANGE`); default 9.80665.

    Returns
    -------
    Alignment
        Length ``lead_in + 2·transition_length + arc_length + lead_out`` [m].
    """
    r = positive("radius", radius, "m")
    lt = non_negative("transition_length", transition_length, "m")
    la = non_negative("arc_length", arc_length, "m")
    if lt == 0.0 and la == 0.0:
        raise InvalidParameterError(
            "transition_length = 0 m and arc_length = 0 m: at least one must be > 0"
        )
    li = non_negative("lead_in", lead_in, "m")
    lo = non_negative("lead_out", lead_out, "m")
    total = li + 2.0 * lt + la + lo
    if total > MAX_LENGTH:
        parts = {"lead_in": li, "transition_length": lt, "arc_length": la, "lead_out": lo}
        name = max(parts, key=parts.get)
        raise InvalidParameterError(
            f"{name} = {parts[name]:g} m: the curve's length lead_in + 2·transition_length + "
            f"arc_length + lead_out = {total:g} m must be <= {MAX_LENGTH:g} m"
        )
    if lt / r > MAX_CLOTHOID_TURN:
        raise InvalidParameterError(
            f"transition_length = {lt:g} m: with radius = {r:g} m each clothoid turns "
            f"{lt / r:g} rad; must be <= {MAX_CLOTHOID_TURN:g} rad (transition_length <= "
            f"{MAX_CLOTHOID_TURN * r:g} m)"
        )
    choice("direction", direction, ("left", "right"))
    kappa = (1.0 if direction == "left" else -1.0) / r
    if cant is not None and speed is not None:
        raise InvalidParameterError(
            f"cant = {cant!r} and speed = {speed!r}: give cant [rad] or speed [m/s] (for the "
            "balancing cant), not both"
        )
    if cant is not None:
        phi = _cant("cant", cant)
    elif speed is not None:
        v = non_negative("speed", speed, "m/s", high=1.0e3)
        phi = balancing_cant(kappa, v, gravity)
        if not abs(phi) < _HALF_PI:  # pragma: no cover - v <= 1e3 m/s keeps it below
            raise InvalidParameterError(
                f"speed = {v:g} m/s: its balancing cant {phi:g} rad on radius = {r:g} m must be "
                "within (−π/2, π/2)"
            )
    else:
        phi = 0.0
    sections: list[Section] = []
    if li > 0.0:
        sections.append(Tangent(li))
    if lt > 0.0:
        sections.append(Clothoid(lt, 0.0, kappa, 0.0, phi))
    if la > 0.0:
        sections.append(Arc(la, kappa, phi))
    if lt > 0.0:
        sections.append(Clothoid(lt, kappa, 0.0, phi, 0.0))
    if lo > 0.0:
        sections.append(Tangent(lo))
    return Alignment(tuple(sections))


def _as_alignment(value: Any) -> Alignment | None:
    """``value`` if it is an :class:`Alignment` or None, else InvalidParameterError."""
    if value is None or isinstance(value, Alignment):
        return value
    raise InvalidParameterError(
        f"guideway: must be a maglev.guideway.Alignment or None, got {type(value).__name__}"
    )


__all__ = [
    "DEFAULT_GRAVITY",
    "EVALUATE_COLUMNS",
    "GRAVITY_RANGE",
    "MAX_BALANCING_SPEED",
    "MAX_CLOTHOID_TURN",
    "MAX_LENGTH",
    "Alignment",
    "Arc",
    "Clothoid",
    "Section",
    "Tangent",
    "balancing_cant",
    "curve",
]
