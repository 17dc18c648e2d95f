"""Model builder: bodies on joints, markers, force elements, rails, magnets and stops,
assembled into the spec that the Rust core validates and runs.

A :class:`ModelBuilder` collects elements by name; :meth:`ModelBuilder.build` hands the
spec to the core and returns a compiled :class:`maglev.Model`. SI units everywhere;
quaternions are ``[w, x, y, z]``; frames: x along the track, y left, z up.

Bodies form a tree: each :class:`Body` has one joint (:class:`FreeJoint`,
:class:`FixedJoint`, :class:`PrismaticJoint`, :class:`RevoluteJoint`) to its parent body or
to the ground. A joint's frame is fixed on the parent (``position``/``orientation`` in the
parent's coordinates; for :class:`FreeJoint` ``frame_position``/``frame_orientation``); the
joint coordinates place the body frame in the joint frame. Loops close through force
elements (:class:`Spring`, :class:`Bushing`, :class:`AirSpring`, :class:`TorsionSpring`,
:class:`EndStop`, :class:`ExternalForce`) between two :class:`Marker` frames: the force and
moment an element computes act on marker ``i``'s body at ``i``'s origin and, equal and
opposite, on marker ``j``'s body (or the ground) at the same point.

Every field is checked here, before the spec reaches the core, so the message names the
element and the field, e.g. ``elements[front_spring].stiffness = -1.0: must be finite and
within [0, 1e+12] [N/m]``: numbers must be real numbers (Python or NumPy scalars; strings are
not converted), finite, of the right length and inside a physical range; names must be
non-empty strings. The core validates everything again and reports unknown or duplicate names
(:class:`maglev.ModelError`).

Physical ranges (module constants): mass (0, :data:`MAX_MASS` = 1e7] kg; inertia components
within ±:data:`MAX_INERTIA` = 1e9 kg·m²; positions and lengths within ±:data:`MAX_COORDINATE`
= 1e6 m; velocities within ±:data:`MAX_SPEED` = 1e3 m/s; angular velocities within
±:data:`MAX_RATE` = 1e4 rad/s; stiffnesses within [0, :data:`MAX_STIFFNESS` = 1e12] N/m
(N·m/rad); dampings within [0, :data:`MAX_DAMPING` = 1e10] N·s/m (N·m·s/rad); forces and
moments within ±:data:`MAX_FORCE` = 1e9 N (N·m); gaps of stops within ±:data:`MAX_GAP` = 1 m;
segments per magnet within [1, :data:`MAX_SEGMENTS` = 1000]; currents within
±:data:`MAX_CURRENT` = 1e5 A; gravity components within ±:data:`MAX_GRAVITY` = 1e3 m/s².

Curved guideway: set :attr:`ModelBuilder.guideway` to a
:class:`maglev.guideway.Alignment` and add a :class:`TrackFrame` — a stateless reference
frame that runs along the alignment at a prescribed speed — and :class:`TrackRail` s, whose
faces follow the alignment. A body whose :class:`FreeJoint` has ``parent`` = the track
frame's name has coordinates relative to the moving, canted track frame (x along the
tangent, y to the left, z up; velocities in body axes relative to it), so a vehicle's
joint coordinates stay small on any curve. World-fixed :class:`Rail` s still work beside it.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from maglev._maglev import InvalidParameterError, Model, ModelError
from maglev._validate import (
    count,
    finite,
    finite_array,
    ignored,
    label,
    non_negative,
    optional_label,
    plain,
    positive,
    refuse,
    show,
)
from maglev.guideway.alignment import Alignment, _as_alignment
from maglev.guideway.spans import Spans
from maglev.magnet import (
    Controller,
    CurrentDriver,
    EmPmLaw,
    LinearLaw,
    PdController,
    StateFeedbackController,
    VoltageCoil,
)
from maglev.tables import ForceTable

Vector = tuple[float, float, float]
Quaternion = tuple[float, float, float, float]
Vector6 = tuple[float, float, float, float, float, float]

IDENTITY: Quaternion = (1.0, 0.0, 0.0, 0.0)
"""The identity quaternion ``[w, x, y, z]``."""

ZERO: Vector = (0.0, 0.0, 0.0)
ZERO6: Vector6 = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)

MAX_MASS = 1.0e7
"""Largest body mass [kg] (a whole train is about 5e5 kg)."""
MAX_INERTIA = 1.0e9
"""Largest magnitude of an inertia component [kg·m²]."""
MAX_COORDINATE = 1.0e6
"""Largest magnitude of a position, offset or length [m] (1000 km)."""
MAX_SPEED = 1.0e3
"""Largest magnitude of an initial or prescribed speed [m/s] (3600 km/h)."""
MAX_ACCELERATION = 1.0e3
"""Largest magnitude of a prescribed acceleration [m/s²]."""
MAX_RATE = 1.0e4
"""Largest magnitude of an initial angular velocity component [rad/s]."""
MAX_ANGLE = 1.0e6
"""Largest magnitude of a joint angle [rad]."""
MAX_STIFFNESS = 1.0e12
"""Largest stiffness [N/m, N·m/rad]."""
MAX_DAMPING = 1.0e10
"""Largest damping coefficient [N·s/m, N·m·s/rad]."""
MAX_FORCE = 1.0e9
"""Largest magnitude of a force [N] or moment [N·m] (a preload, an external force)."""
MAX_GAP = 1.0
"""Largest magnitude of a stop's gap [m]."""
MAX_SEGMENTS = 1000
"""Most pole-face segments per magnet (the cost of a step grows with them)."""
MAX_CURRENT = 1.0e5
"""Largest magnitude of a coil current [A]."""
MAX_POLE_LENGTH = 10.0
"""Longest pole face [m]."""
MAX_GRAVITY = 1.0e3
"""Largest magnitude of a gravity component [m/s²]."""


def box_inertia(mass: float, size: Sequence[float]) -> np.ndarray:
    """Inertia tensor [kg·m²] of a uniform box of ``mass`` [kg] with edge lengths ``size``
    = (x, y, z) [m] about its centre: ``m/12 · diag(y²+z², x²+z², x²+y²)``."""
    a, b, c = (float(s) for s in size)
    return mass / 12.0 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])


# ---- argument checks ----------------------------------------------------------------------
def _vector(
    name: str, value, n: int, unit: str, magnitude: float | None = MAX_COORDINATE
) -> tuple[float, ...]:
    """``value`` as a tuple of ``n`` finite floats (each within ±``magnitude``), else
    InvalidParameterError naming it (and the component)."""
    if isinstance(value, str | bytes | dict):
        raise refuse(name, value, f"{n} real numbers", unit)
    try:
        items = list(value)
    except TypeError:
        raise refuse(name, value, f"{n} real numbers", unit) from None
    if len(items) != n:
        raise InvalidParameterError(
            f"{name} = {show(value)}: must be {n} real numbers [{unit}] (got {len(items)})"
        )
    return tuple(finite(f"{name}[{k}]", x, unit, magnitude=magnitude) for k, x in enumerate(items))


def _quaternion(name: str, value) -> Quaternion:
    """``value`` as a non-zero quaternion (not normalised; the core normalises)."""
    q = _vector(name, value, 4, "quaternion [w, x, y, z]", None)
    if math.hypot(*q) < 1e-12:
        raise InvalidParameterError(f"{name} = {value!r}: must be a non-zero quaternion")
    return q  # type: ignore[return-value]


def _axis(name: str, value) -> Vector:
    """``value`` as a non-zero 3-vector (the core normalises it)."""
    a = _vector(name, value, 3, "direction", None)
    if math.hypot(*a) < 1e-12:
        raise InvalidParameterError(f"{name} = {value!r}: must be a non-zero direction")
    return a  # type: ignore[return-value]


def _set(obj, attr: str, value) -> None:
    object.__setattr__(obj, attr, value)


def _floats(values: Sequence[float]) -> list[float]:
    return [float(v) for v in values]


# ---- joints -------------------------------------------------------------------------------
@dataclass(frozen=True)
class FreeJoint:
    """Six-DOF joint. Coordinates: body origin position [m] and attitude quaternion relative
    to the joint frame; velocities: angular velocity [rad/s] and origin velocity [m/s], both
    in body axes.

    Attributes
    ----------
    parent : str or None
        Parent body; default None (the ground).
    position : 3 floats
        Initial body origin in the joint frame [m]; default (0, 0, 0).
    orientation : 4 floats
        Initial attitude quaternion [w, x, y, z], body → joint frame; default identity.
    angular_velocity : 3 floats
        Initial angular velocity in body axes [rad/s]; default zero.
    velocity : 3 floats
        Initial origin velocity in body axes [m/s]; default zero.
    frame_position : 3 floats
        Joint frame origin in parent (or world) coordinates [m]; default (0, 0, 0).
    frame_orientation : 4 floats
        Joint frame → parent (or world) quaternion [w, x, y, z]; default identity.
    """

    parent: str | None = None
    position: Vector = ZERO
    orientation: Quaternion = IDENTITY
    angular_velocity: Vector = ZERO
    velocity: Vector = ZERO
    frame_position: Vector = ZERO
    frame_orientation: Quaternion = IDENTITY

    def __post_init__(self) -> None:
        optional_label("FreeJoint.parent", self.parent)
        _set(self, "position", _vector("FreeJoint.position", self.position, 3, "m"))
        _set(self, "orientation", _quaternion("FreeJoint.orientation", self.orientation))
        _set(
            self,
            "angular_velocity",
            _vector("FreeJoint.angular_velocity", self.angular_velocity, 3, "rad/s", MAX_RATE),
        )
        _set(self, "velocity", _vector("FreeJoint.velocity", self.velocity, 3, "m/s", MAX_SPEED))
        _set(
            self, "frame_position", _vector("FreeJoint.frame_position", self.frame_position, 3, "m")
        )
        _set(
            self,
            "frame_orientation",
            _quaternion("FreeJoint.frame_orientation", self.frame_orientation),
        )

    def spec(self) -> dict:
        """The joint as the core's ``JointSpec`` dict."""
        return {
            "type": "free",
            "parent": self.parent,
            "position": _floats(self.frame_position),
            "orientation": _floats(self.frame_orientation),
            "axis": None,
            "q0": [*_floats(self.position), *_floats(self.orientation)],
            "v0": [*_floats(self.angular_velocity), *_floats(self.velocity)],
        }


@dataclass(frozen=True)
class FixedJoint:
    """Zero-DOF joint: the body frame is welded to the joint frame.

    Attributes
    ----------
    parent : str or None
        Parent body; default None (the ground).
    position : 3 floats
        Joint (= body) frame origin in parent (or world) coordinates [m]; default (0, 0, 0).
    orientation : 4 floats
        Joint frame → parent quaternion [w, x, y, z]; default identity.
    """

    parent: str | None = None
    position: Vector = ZERO
    orientation: Quaternion = IDENTITY

    def __post_init__(self) -> None:
        optional_label("FixedJoint.parent", self.parent)
        _set(self, "position", _vector("FixedJoint.position", self.position, 3, "m"))
        _set(self, "orientation", _quaternion("FixedJoint.orientation", self.orientation))

    def spec(self) -> dict:
        """The joint as the core's ``JointSpec`` dict."""
        return {
            "type": "fixed",
            "parent": self.parent,
            "position": _floats(self.position),
            "orientation": _floats(self.orientation),
            "axis": None,
            "q0": [],
            "v0": [],
        }


@dataclass(frozen=True)
class PrismaticJoint:
    """One-DOF linear guide: the body origin sits at ``s · axis`` in the joint frame, with the
    body axes parallel to the joint frame's. Coordinate ``s`` [m], velocity ``ṡ`` [m/s].

    Attributes
    ----------
    axis : 3 floats
        Sliding direction in joint-frame coordinates (normalised by the core; non-zero).
    parent : str or None
        Parent body; default None (the ground).
    position : 3 floats
        Joint frame origin in parent (or world) coordinates [m]; default (0, 0, 0).
    orientation : 4 floats
        Joint frame → parent quaternion [w, x, y, z]; default identity.
    initial_position : float
        Initial ``s`` [m]; default 0.
    initial_velocity : float
        Initial ``ṡ`` [m/s]; default 0.
    """

    axis: Vector
    parent: str | None = None
    position: Vector = ZERO
    orientation: Quaternion = IDENTITY
    initial_position: float = 0.0
    initial_velocity: float = 0.0

    def __post_init__(self) -> None:
        optional_label("PrismaticJoint.parent", self.parent)
        _set(self, "axis", _axis("PrismaticJoint.axis", self.axis))
        _set(self, "position", _vector("PrismaticJoint.position", self.position, 3, "m"))
        _set(self, "orientation", _quaternion("PrismaticJoint.orientation", self.orientation))
        _set(
            self,
            "initial_position",
            finite(
                "PrismaticJoint.initial_position",
                self.initial_position,
                "m",
                magnitude=MAX_COORDINATE,
            ),
        )
        _set(
            self,
            "initial_velocity",
            finite(
                "PrismaticJoint.initial_velocity", self.initial_velocity, "m/s", magnitude=MAX_SPEED
            ),
        )

    def spec(self) -> dict:
        """The joint as the core's ``JointSpec`` dict."""
        return {
            "type": "prismatic",
            "parent": self.parent,
            "position": _floats(self.position),
            "orientation": _floats(self.orientation),
            "axis": _floats(self.axis),
            "q0": [self.initial_position],
            "v0": [self.initial_velocity],
        }


@dataclass(frozen=True)
class RevoluteJoint:
    """One-DOF hinge: the body frame is the joint frame rotated by ``θ`` about ``axis``
    through the joint-frame origin. Coordinate ``θ`` [rad], velocity ``θ̇`` [rad/s].

    Attributes
    ----------
    axis : 3 floats
        Hinge axis in joint-frame coordinates (normalised by the core; non-zero).
    parent : str or None
        Parent body; default None (the ground).
    position : 3 floats
        Joint frame origin (the hinge point) in parent (or world) coordinates [m]; default 0.
    orientation : 4 floats
        Joint frame → parent quaternion [w, x, y, z]; default identity.
    initial_angle : float
        Initial ``θ`` [rad]; default 0.
    initial_rate : float
        Initial ``θ̇`` [rad/s]; default 0.
    """

    axis: Vector
    parent: str | None = None
    position: Vector = ZERO
    orientation: Quaternion = IDENTITY
    initial_angle: float = 0.0
    initial_rate: float = 0.0

    def __post_init__(self) -> None:
        optional_label("RevoluteJoint.parent", self.parent)
        _set(self, "axis", _axis("RevoluteJoint.axis", self.axis))
        _set(self, "position", _vector("RevoluteJoint.position", self.position, 3, "m"))
        _set(self, "orientation", _quaternion("RevoluteJoint.orientation", self.orientation))
        _set(
            self,
            "initial_angle",
            finite("RevoluteJoint.initial_angle", self.initial_angle, "rad", magnitude=MAX_ANGLE),
        )
        _set(
            self,
            "initial_rate",
            finite("RevoluteJoint.initial_rate", self.initial_rate, "rad/s", magnitude=MAX_RATE),
        )

    def spec(self) -> dict:
        """The joint as the core's ``JointSpec`` dict."""
        return {
            "type": "revolute",
            "parent": self.parent,
            "position": _floats(self.position),
            "orientation": _floats(self.orientation),
            "axis": _floats(self.axis),
            "q0": [self.initial_angle],
            "v0": [self.initial_rate],
        }


Joint = FreeJoint | FixedJoint | PrismaticJoint | RevoluteJoint


@dataclass(frozen=True)
class Body:
    """A rigid body.

    Attributes
    ----------
    name : str
        Unique name.
    mass : float
        Mass [kg], within (0, :data:`MAX_MASS` = 1e7].
    inertia : 3×3 array or 3 floats
        Inertia about the centre of mass in body axes [kg·m²], or its diagonal; components
        within ±:data:`MAX_INERTIA` = 1e9 (the core checks that it is symmetric, positive
        definite and physical).
    com : 3 floats
        Centre of mass in body coordinates [m], within ±1e6; default the body origin.
    joint : FreeJoint, FixedJoint, PrismaticJoint or RevoluteJoint
        Joint to the parent (or the ground); default a free joint to the ground.
    """

    name: str
    mass: float
    inertia: Sequence
    com: Vector = ZERO
    joint: Joint = field(default_factory=FreeJoint)

    def __post_init__(self) -> None:
        path = f"bodies[{label('Body.name', self.name)}]"
        _set(self, "mass", positive(f"{path}.mass", self.mass, "kg", high=MAX_MASS))
        _inertia(f"{path}.inertia", self.inertia)
        _set(self, "com", _vector(f"{path}.com", self.com, 3, "m"))
        if not isinstance(self.joint, FreeJoint | FixedJoint | PrismaticJoint | RevoluteJoint):
            raise ModelError(
                f"{path}.joint: must be a FreeJoint, FixedJoint, PrismaticJoint or "
                f"RevoluteJoint, got {type(self.joint).__name__}"
            )

    def spec(self) -> dict:
        """The body as the core's ``BodySpec`` dict."""
        return {
            "name": self.name,
            "mass": float(self.mass),
            "com": _floats(self.com),
            "inertia": _inertia(f"bodies[{self.name}].inertia", self.inertia).tolist(),
            "joint": self.joint.spec(),
        }


def _inertia(name: str, value) -> np.ndarray:
    """``value`` (3×3 or its diagonal) as a finite 3×3 float array with components within
    ±MAX_INERTIA [kg·m²], else InvalidParameterError naming it."""
    inertia = finite_array(name, value, "kg·m²", low=-MAX_INERTIA, high=MAX_INERTIA)
    if inertia.shape == (3,):
        inertia = np.diag(inertia)
    if inertia.shape != (3, 3):
        raise InvalidParameterError(
            f"{name}: must be a 3×3 tensor or its 3-element diagonal [kg·m²], got shape "
            f"{inertia.shape}"
        )
    return inertia


@dataclass(frozen=True)
class TrackFrame:
    """A reference frame that runs along the guideway (:attr:`ModelBuilder.guideway`) at a
    prescribed motion: its frame IS the track frame at
    ``s(t) = start + speed·t + acceleration·t²/2``. It has no state, no mass and no inertia
    (it is not a :class:`Body`; :meth:`spec` writes it as a body of mass 0 on a ``"track"``
    joint to the ground, and the core needs :attr:`ModelBuilder.guideway` for it).

    Its axes: origin on the alignment's centre line, x along the tangent, y to the left and
    z up, both turned about x by the cant (positive cant raises the left side). Other bodies
    use it as their parent: a :class:`FreeJoint` with ``parent`` = this frame's ``name`` has
    position and attitude relative to the moving track frame, and its ``velocity`` /
    ``angular_velocity`` are given relative to it (body axes), so a vehicle riding along
    has small coordinates. In the state vector the core carries that body's velocities as
    its *absolute* body-axes velocity (so its world motion stays continuous where the
    frame's rotation rate steps at a section joint); ``docs/track.md`` has the equations. Its world
    motion is the velocity ``ṡ·t̂`` and the angular velocity ``ṡ·(κ ẑ + φ′ t̂)`` (``t̂`` the
    unit tangent, ``κ`` the curvature [1/m], ``φ′`` the cant rate [rad/m]). The run ends with an
    ``end_of_guideway`` event when ``s(t)`` leaves [0, length].

    Attributes
    ----------
    name : str
        Unique name (among bodies); default ``"track"``.
    start : float
        Track coordinate at t = 0, ``s0`` [m], within ±1e6; default 0.
    speed : float
        Speed along the track at t = 0, ``ṡ(0)`` [m/s], within ±1e3; default 0.
    acceleration : float
        Constant acceleration along the track ``s̈`` [m/s²], within ±1e3; default 0.
    """

    name: str = "track"
    start: float = 0.0
    speed: float = 0.0
    acceleration: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise InvalidParameterError(
                f"TrackFrame.name = {self.name!r}: must be a non-empty string"
            )
        path = f"bodies[{self.name}]"
        _set(self, "start", finite(f"{path}.start", self.start, "m", magnitude=MAX_COORDINATE))
        _set(self, "speed", finite(f"{path}.speed", self.speed, "m/s", magnitude=MAX_SPEED))
        _set(
            self,
            "acceleration",
            finite(f"{path}.acceleration", self.acceleration, "m/s²", magnitude=MAX_ACCELERATION),
        )

    def position(self, t):
        """Track coordinate ``s(t) = start + speed·t + acceleration·t²/2`` [m] at time(s)
        ``t`` [s]."""
        t = np.asarray(t, dtype=float)
        s = self.start + self.speed * t + 0.5 * self.acceleration * t * t
        return float(s) if s.ndim == 0 else s

    def spec(self) -> dict:
        """The frame as the core's ``BodySpec`` dict: mass 0, zero inertia and the joint
        ``{"type": "track", "parent": None, "s0", "speed", "acceleration"}``."""
        return {
            "name": self.name,
            "mass": 0.0,
            "com": [0.0, 0.0, 0.0],
            "inertia": [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]],
            "joint": {
                "type": "track",
                "parent": None,
                "s0": self.start,
                "speed": self.speed,
                "acceleration": self.acceleration,
            },
        }


# ---- markers and force elements -----------------------------------------------------------
@dataclass(frozen=True)
class Marker:
    """A named frame fixed on a body, or on the ground, that force elements connect.

    Attributes
    ----------
    name : str
        Unique name.
    body : str or None
        Carrying body; default None (the ground: position and orientation are in world
        coordinates).
    position : 3 floats
        Origin in body (or world) coordinates [m]; default (0, 0, 0).
    orientation : 4 floats
        Marker → body (or world) quaternion [w, x, y, z]; default identity.
    """

    name: str
    body: str | None = None
    position: Vector = ZERO
    orientation: Quaternion = IDENTITY

    def __post_init__(self) -> None:
        path = f"markers[{label('Marker.name', self.name)}]"
        optional_label(f"{path}.body", self.body)
        _set(self, "position", _vector(f"{path}.position", self.position, 3, "m"))
        _set(self, "orientation", _quaternion(f"{path}.orientation", self.orientation))

    def spec(self) -> dict:
        """The marker as the core's ``MarkerSpec`` dict."""
        return {
            "name": self.name,
            "body": self.body,
            "position": _floats(self.position),
            "orientation": _floats(self.orientation),
        }


@dataclass(frozen=True)
class Spring:
    """Point-to-point spring-damper between the origins of markers ``i`` and ``j``.

    Tension ``T = preload + k (L − free_length) + d L̇`` [N] along the line between the
    origins, ``L`` their distance [m]; a positive tension pulls them together. A preloaded
    spring carries ``preload`` at its free length. Undefined (no force) at ``L = 0``.

    Attributes
    ----------
    name : str
        Unique name.
    marker_i, marker_j : str
        The two markers.
    stiffness : float
        ``k`` [N/m] (≥ 0).
    free_length : float
        Length at which the tension is ``preload`` [m] (≥ 0).
    damping : float
        ``d`` [N·s/m] (≥ 0); default 0.
    preload : float
        Tension at the free length [N]; default 0.
    """

    name: str
    marker_i: str
    marker_j: str
    stiffness: float
    free_length: float
    damping: float = 0.0
    preload: float = 0.0

    def __post_init__(self) -> None:
        path = _element_path(self)
        _set(self, "stiffness", _stiffness(f"{path}.stiffness", self.stiffness, "N/m"))
        _set(
            self,
            "free_length",
            non_negative(f"{path}.free_length", self.free_length, "m", high=MAX_COORDINATE),
        )
        _set(self, "damping", _damping(f"{path}.damping", self.damping, "N·s/m"))
        _set(self, "preload", _force(f"{path}.preload", self.preload, "N"))

    def spec(self) -> dict:
        """The element as the core's ``ElementSpec`` dict."""
        return {
            "type": "spring",
            "name": self.name,
            "marker_i": self.marker_i,
            "marker_j": self.marker_j,
            "stiffness": self.stiffness,
            "damping": self.damping,
            "free_length": self.free_length,
            "preload": self.preload,
        }


def _element_path(element) -> str:
    """``elements[<name>]`` after checking the element's name and marker names."""
    kind = type(element).__name__
    path = f"elements[{label(f'{kind}.name', element.name)}]"
    for attr in ("marker_i", "marker_j"):
        if hasattr(element, attr):
            label(f"{path}.{attr}", getattr(element, attr))
    return path


def _stiffness(name: str, value, unit: str) -> float:
    return non_negative(name, value, unit, high=MAX_STIFFNESS)


def _damping(name: str, value, unit: str) -> float:
    return non_negative(name, value, unit, high=MAX_DAMPING)


def _force(name: str, value, unit: str) -> float:
    return finite(name, value, unit, magnitude=MAX_FORCE)


def _six(path: str, value, unit: str, sign: bool) -> Vector6:
    """Six components: stiffnesses/dampings (``sign``: translational three then rotational
    three, each within [0, MAX_STIFFNESS] or [0, MAX_DAMPING]) or offsets/preloads."""
    if not sign:
        high = MAX_FORCE if unit.startswith("N") else MAX_COORDINATE
        return _vector(path, value, 6, unit, high)  # type: ignore[return-value]
    v = _vector(path, value, 6, unit, None)
    high = MAX_DAMPING if "s" in unit.split(",")[0] else MAX_STIFFNESS
    for k, x in enumerate(v):
        non_negative(f"{path}[{k}]", x, unit, high=high)
    return v  # type: ignore[return-value]


@dataclass(frozen=True)
class Bushing:
    """Linear 6-DOF bushing, diagonal in marker ``j``'s axes.

    With the displacement of ``i`` relative to ``j``, ``u = [d; θ]`` (translation [m] and
    rotation vector [rad], ``j`` axes), the wrench on ``i`` is
    ``preload − K (u − offset) − C u̇`` (force [N] then moment [N·m], ``j`` axes), applied at
    ``i``'s origin; the reaction acts on ``j``'s body at the same point.

    Attributes
    ----------
    name : str
        Unique name.
    marker_i, marker_j : str
        The two markers (``j``'s axes are the bushing's).
    stiffness : 6 floats
        ``[kx, ky, kz, krx, kry, krz]`` [N/m, N/m, N/m, N·m/rad ×3] (each ≥ 0).
    damping : 6 floats
        ``[cx, cy, cz, crx, cry, crz]`` [N·s/m ×3, N·m·s/rad ×3] (each ≥ 0); default zero.
    offset : 6 floats
        Unloaded displacement ``[dx, dy, dz, θx, θy, θz]`` [m, rad]; default zero.
    preload : 6 floats
        Constant wrench on ``i`` [N ×3, N·m ×3], ``j`` axes; default zero.
    """

    name: str
    marker_i: str
    marker_j: str
    stiffness: Vector6
    damping: Vector6 = ZERO6
    offset: Vector6 = ZERO6
    preload: Vector6 = ZERO6

    def __post_init__(self) -> None:
        path = _element_path(self)
        _set(self, "stiffness", _six(f"{path}.stiffness", self.stiffness, "N/m, N·m/rad", True))
        _set(self, "damping", _six(f"{path}.damping", self.damping, "N·s/m, N·m·s/rad", True))
        _set(self, "offset", _six(f"{path}.offset", self.offset, "m, rad", False))
        _set(self, "preload", _six(f"{path}.preload", self.preload, "N, N·m", False))

    def spec(self) -> dict:
        """The element as the core's ``ElementSpec`` dict."""
        return {
            "type": "bushing",
            "name": self.name,
            "marker_i": self.marker_i,
            "marker_j": self.marker_j,
            "stiffness": list(self.stiffness),
            "damping": list(self.damping),
            "offset": list(self.offset),
            "preload": list(self.preload),
        }


@dataclass(frozen=True)
class AirSpring:
    """Air spring between an upper marker ``i`` and a lower marker ``j`` (its z axis is the
    spring axis): vertical stiffness and damping about a free height plus a vertical
    preload (the static load it carries at its free height), lateral (x, y of ``j``) shear
    stiffness and damping; no rotational stiffness.

    Attributes
    ----------
    name : str
        Unique name.
    marker_i : str
        Upper marker (on the body it carries).
    marker_j : str
        Lower marker; its z axis is the spring axis.
    vertical_stiffness : float
        [N/m] (≥ 0).
    vertical_damping : float
        [N·s/m] (≥ 0); default 0.
    lateral_stiffness : float
        [N/m] (≥ 0); default 0.
    lateral_damping : float
        [N·s/m] (≥ 0); default 0.
    free_height : float
        Height of ``i`` above ``j`` at which the spring carries exactly ``preload`` [m];
        default 0.
    preload : float
        Vertical force pushing ``i`` up at the free height [N]; default 0.
    """

    name: str
    marker_i: str
    marker_j: str
    vertical_stiffness: float
    vertical_damping: float = 0.0
    lateral_stiffness: float = 0.0
    lateral_damping: float = 0.0
    free_height: float = 0.0
    preload: float = 0.0

    def __post_init__(self) -> None:
        path = _element_path(self)
        for attr, unit in (
            ("vertical_stiffness", "N/m"),
            ("vertical_damping", "N·s/m"),
            ("lateral_stiffness", "N/m"),
            ("lateral_damping", "N·s/m"),
        ):
            check = _damping if attr.endswith("damping") else _stiffness
            _set(self, attr, check(f"{path}.{attr}", getattr(self, attr), unit))
        _set(
            self,
            "free_height",
            finite(f"{path}.free_height", self.free_height, "m", magnitude=MAX_COORDINATE),
        )
        _set(self, "preload", _force(f"{path}.preload", self.preload, "N"))

    def spec(self) -> dict:
        """The element as the core's ``ElementSpec`` dict."""
        return {
            "type": "air_spring",
            "name": self.name,
            "marker_i": self.marker_i,
            "marker_j": self.marker_j,
            "vertical_stiffness": self.vertical_stiffness,
            "vertical_damping": self.vertical_damping,
            "lateral_stiffness": self.lateral_stiffness,
            "lateral_damping": self.lateral_damping,
            "free_height": self.free_height,
            "preload": self.preload,
        }


@dataclass(frozen=True)
class TorsionSpring:
    """Torsion spring about marker ``j``'s z axis (e.g. an anti-roll beam): with the relative
    rotation angle ``φ`` [rad] of ``i`` about that axis, the moment on ``i`` is
    ``preload − k (φ − free_angle) − d φ̇`` [N·m].

    Attributes
    ----------
    name : str
        Unique name.
    marker_i, marker_j : str
        The two markers (``j``'s z axis is the torsion axis).
    stiffness : float
        ``k`` [N·m/rad] (≥ 0).
    damping : float
        ``d`` [N·m·s/rad] (≥ 0); default 0.
    free_angle : float
        Unloaded angle [rad]; default 0.
    preload : float
        Moment at the free angle [N·m]; default 0.
    """

    name: str
    marker_i: str
    marker_j: str
    stiffness: float
    damping: float = 0.0
    free_angle: float = 0.0
    preload: float = 0.0

    def __post_init__(self) -> None:
        path = _element_path(self)
        _set(self, "stiffness", _stiffness(f"{path}.stiffness", self.stiffness, "N·m/rad"))
        _set(self, "damping", _damping(f"{path}.damping", self.damping, "N·m·s/rad"))
        _set(
            self,
            "free_angle",
            finite(f"{path}.free_angle", self.free_angle, "rad", magnitude=MAX_ANGLE),
        )
        _set(self, "preload", _force(f"{path}.preload", self.preload, "N·m"))

    def spec(self) -> dict:
        """The element as the core's ``ElementSpec`` dict."""
        return {
            "type": "torsion",
            "name": self.name,
            "marker_i": self.marker_i,
            "marker_j": self.marker_j,
            "stiffness": self.stiffness,
            "damping": self.damping,
            "free_angle": self.free_angle,
            "preload": self.preload,
        }


@dataclass(frozen=True)
class EndStop:
    """Unilateral end stop along marker ``j``'s z axis (a guide's travel limit, a landing
    skid). With the travel ``s = z_j · (r_i − r_j)`` [m], beyond ``upper`` it pushes ``i``
    back with ``max(0, k (s − upper) + d ṡ)``, below ``lower`` with
    ``max(0, k (lower − s) − d ṡ)``; it is free in between and never pulls.

    Attributes
    ----------
    name : str
        Unique name.
    marker_i, marker_j : str
        The two markers (``j``'s z axis is the stop axis).
    stiffness : float
        Contact stiffness [N/m] (> 0).
    lower : float or None
        Lower limit of ``s`` [m]; default None (no lower stop).
    upper : float or None
        Upper limit of ``s`` [m]; default None (no upper stop); ≥ ``lower``.
    damping : float
        Contact damping [N·s/m] (≥ 0); default 0.
    """

    name: str
    marker_i: str
    marker_j: str
    stiffness: float
    lower: float | None = None
    upper: float | None = None
    damping: float = 0.0

    def __post_init__(self) -> None:
        path = _element_path(self)
        _set(
            self,
            "stiffness",
            positive(f"{path}.stiffness", self.stiffness, "N/m", high=MAX_STIFFNESS),
        )
        _set(self, "damping", _damping(f"{path}.damping", self.damping, "N·s/m"))
        for attr in ("lower", "upper"):
            value = getattr(self, attr)
            if value is not None:
                _set(self, attr, finite(f"{path}.{attr}", value, "m", magnitude=MAX_COORDINATE))
        if self.lower is not None and self.upper is not None and self.lower > self.upper:
            raise InvalidParameterError(
                f"{path}.lower = {self.lower} m: must be <= upper = {self.upper} m"
            )

    def spec(self) -> dict:
        """The element as the core's ``ElementSpec`` dict."""
        return {
            "type": "stop",
            "name": self.name,
            "marker_i": self.marker_i,
            "marker_j": self.marker_j,
            "lower": self.lower,
            "upper": self.upper,
            "stiffness": self.stiffness,
            "damping": self.damping,
        }


@dataclass(frozen=True)
class ExternalForce:
    """A constant force and moment in world axes on marker ``i``'s body at ``i``'s origin,
    from outside the model (no reaction), e.g. a disturbance force.

    Attributes
    ----------
    name : str
        Unique name.
    marker_i : str
        Marker the force acts at.
    force : 3 floats
        Force in world axes [N]; default zero.
    moment : 3 floats
        Moment in world axes [N·m]; default zero.
    """

    name: str
    marker_i: str
    force: Vector = ZERO
    moment: Vector = ZERO

    def __post_init__(self) -> None:
        path = _element_path(self)
        _set(self, "force", _vector(f"{path}.force", self.force, 3, "N", MAX_FORCE))
        _set(self, "moment", _vector(f"{path}.moment", self.moment, 3, "N·m", MAX_FORCE))

    def spec(self) -> dict:
        """The element as the core's ``ElementSpec`` dict."""
        return {
            "type": "force",
            "name": self.name,
            "marker_i": self.marker_i,
            "force": list(self.force),
            "moment": list(self.moment),
        }


Element = Spring | Bushing | AirSpring | TorsionSpring | EndStop | ExternalForce


@dataclass(frozen=True)
class Rail:
    """A rail face, fixed in the world. Its frame's z axis is the gap normal, from the pole
    face towards the rail; its origin lies on the face; its x axis is the track direction,
    along which the track coordinate ``s = x_rail · (r − origin)`` grows.

    Attributes
    ----------
    name : str
        Unique name.
    origin : 3 floats
        Frame origin in world coordinates [m]; default (0, 0, 0).
    orientation : 4 floats
        Rail → world quaternion [w, x, y, z]; default identity (normal +z: a rail above
        the magnet, as on the conveyor).
    body : str or None
        Body carrying the rail (a moving rail: a span or beam on its supports — the magnet
        and stop forces react on it); default None (the ground). ``origin`` and
        ``orientation`` are then in that body's frame.
    vertical_profile : profile or None
        Displacement of the rail face along the gap normal over ``s`` [m] (irregularity plus
        any deflection; positive opens the gap) — anything with arrays ``s`` [m] and ``z``
        [m], e.g. :class:`maglev.guideway.Profile`; interpolated by a C2 cubic spline in the
        core. A non-uniform grid is resampled linearly onto its mean spacing. A magnet that
        leaves the profile ends the run with an ``end_of_guideway`` event. Default None
        (a flat face).
    """

    name: str
    origin: Vector = (0.0, 0.0, 0.0)
    orientation: Quaternion = (1.0, 0.0, 0.0, 0.0)
    vertical_profile: Any = None
    body: str | None = None

    def __post_init__(self) -> None:
        path = f"rails[{label('Rail.name', self.name)}]"
        _set(self, "origin", _vector(f"{path}.origin", self.origin, 3, "m"))
        _set(self, "orientation", _quaternion(f"{path}.orientation", self.orientation))
        optional_label(f"{path}.body", self.body)
        if self.vertical_profile is not None:
            _uniform_profile_spec(f"{path}.vertical_profile", self.vertical_profile)

    def spec(self) -> dict:
        """The rail as the core's ``RailSpec`` dict."""
        out = {
            "name": self.name,
            "body": self.body,
            "origin": _floats(self.origin),
            "orientation": _floats(self.orientation),
        }
        if self.vertical_profile is not None:
            out["vertical_profile"] = _uniform_profile_spec(
                f"rails[{self.name}].vertical_profile", self.vertical_profile
            )
        return out


@dataclass(frozen=True)
class TrackRail:
    """A rail face that follows the guideway (:attr:`ModelBuilder.guideway`), placed in the
    track cross-section: at the alignment's ``s`` the face point is
    ``P(s) = c(s) + (lateral + Y(s))·y_t + (height + Z(s))·z_t`` and its gap normal
    ``n = −sin(roll)·y_t + cos(roll)·z_t`` (``c`` the centre line, ``y_t``/``z_t`` the
    canted track frame's left and up axes). A magnet's or stop's point ``r`` reads the rail
    at the ``s`` of the track's normal plane through it, ``(r − c(s))·t(s) = 0``; the gap is
    ``n·(P − r)`` (positive when the pole is clear of the face). A point that leaves the
    alignment (or a profile) ends the run with an ``end_of_guideway`` event.

    Attributes
    ----------
    name : str
        Unique name (among rails).
    lateral : float
        Offset ``d`` of the face from the centre line along the track's y axis [m],
        positive to the left, within ±100; default 0.
    height : float
        Height ``h`` of the face along the track's (canted) z axis [m], positive up,
        within ±100; default 0.
    roll : float
        Angle ``θ`` of the face normal about the tangent [rad], within ±2π; default 0: normal
        +z_t, a rail above the magnet (the conveyor hangs under its rails); ``±π/2`` is a
        lateral guidance face (normal ``∓y_t``).
    vertical_profile : profile or None
        Displacement ``Z(s)`` of the face along ``z_t`` over the alignment's ``s`` [m]
        (positive opens the gap of a ``roll = 0`` rail) — anything with arrays ``s`` [m] and
        ``z`` [m], e.g. :class:`maglev.guideway.Profile`; resampled like :class:`Rail`'s.
        Default None (none).
    lateral_profile : profile or None
        Displacement ``Y(s)`` of the face along ``y_t`` (positive to the left) over ``s``
        [m], with arrays ``s`` and ``z`` (``z`` holds ``Y``) as for ``vertical_profile``.
        Default None (none).
    spans : str or None
        Name of the row of flexible spans (:class:`maglev.guideway.Spans` added to the
        builder) that carries the rail: its face moves down with their deflection and
        every magnet and stop force on it loads them. Default None (a rigid guideway).
    """

    name: str
    lateral: float = 0.0
    height: float = 0.0
    roll: float = 0.0
    vertical_profile: Any = None
    lateral_profile: Any = None
    spans: str | None = None

    def __post_init__(self) -> None:
        path = f"rails[{label('TrackRail.name', self.name)}]"
        _set(self, "lateral", finite(f"{path}.lateral", self.lateral, "m", magnitude=MAX_GAP * 100))
        _set(self, "height", finite(f"{path}.height", self.height, "m", magnitude=MAX_GAP * 100))
        _set(self, "roll", finite(f"{path}.roll", self.roll, "rad", magnitude=2.0 * math.pi))
        for attr in ("vertical_profile", "lateral_profile"):
            if getattr(self, attr) is not None:
                _uniform_profile_spec(f"{path}.{attr}", getattr(self, attr))
        optional_label(f"{path}.spans", self.spans)

    def frame(self, alignment: Any, s) -> tuple[np.ndarray, np.ndarray]:
        """The face point ``P(s)`` (n, 3) [m, world] and the rail frame (n, 3, 3) — columns
        the tangent, the in-face direction and the gap normal, ``R(s)·R_x(roll)`` — at track
        coordinates ``s`` [m] of ``alignment`` (the model's guideway), with the profiles
        interpolated by the core's profile spline (C2 not-a-knot on the spec's grid).

        Raises
        ------
        maglev.InvalidParameterError
            If an ``s`` lies off the alignment or off a profile.
        """
        from maglev._maglev import ProfileCore

        s = np.atleast_1d(np.asarray(s, dtype=float))
        origins, rotations = alignment.track_frame(s)
        offsets = {}
        for attr in ("vertical_profile", "lateral_profile"):
            profile = getattr(self, attr)
            if profile is None:
                offsets[attr] = np.zeros_like(s)
                continue
            grid = _uniform_profile_spec(f"rails[{self.name}].{attr}", profile)
            knots = grid["s0"] + grid["spacing"] * np.arange(len(grid["values"]))
            if np.any(s < knots[0]) or np.any(s > knots[-1]):
                raise InvalidParameterError(
                    f"rails[{self.name}].{attr}: s must lie within [{knots[0]}, {knots[-1]}] "
                    f"m, got [{s.min()}, {s.max()}]"
                )
            core = ProfileCore(grid["s0"], grid["spacing"], list(grid["values"]))
            offsets[attr] = core.evaluate(np.ascontiguousarray(s))[0]
        left, up = rotations[:, :, 1], rotations[:, :, 2]
        points = (
            origins
            + (self.lateral + offsets["lateral_profile"])[:, None] * left
            + (self.height + offsets["vertical_profile"])[:, None] * up
        )
        c, sn = math.cos(self.roll), math.sin(self.roll)
        roll = np.array([[1.0, 0.0, 0.0], [0.0, c, -sn], [0.0, sn, c]])
        return points, rotations @ roll

    def spec(self) -> dict:
        """The rail as the core's ``RailSpec`` dict with the ``"track"`` key (``origin``,
        ``orientation`` and ``body`` left at their defaults)."""
        out: dict[str, Any] = {
            "name": self.name,
            "track": {"lateral": self.lateral, "height": self.height, "roll": self.roll},
        }
        if self.spans is not None:
            out["track"]["spans"] = self.spans
        for attr in ("vertical_profile", "lateral_profile"):
            profile = getattr(self, attr)
            if profile is not None:
                out[attr] = _uniform_profile_spec(f"rails[{self.name}].{attr}", profile)
        return out


MAX_PROFILE_POINTS = 10_000_000
"""Most samples of a rail profile (its spec is written out as JSON: about 20 bytes each)."""
MAX_PROFILE_VALUE = 1.0
"""Largest magnitude of a rail profile's displacement [m]."""


def _shared_tables(magnets: list, specs: list[dict]) -> dict[str, dict]:
    """Writes a force table that several magnets share (the same :class:`ForceTable`
    object) once: returns the spec's ``tables`` and points those magnets' laws at it
    (``{"type": "table_ref", "name": …}``) in ``specs``, in place."""
    groups: dict[int, list[int]] = {}
    for k, m in enumerate(magnets):
        if isinstance(m.law, ForceTable):
            groups.setdefault(id(m.law), []).append(k)
    tables = {}
    for members in groups.values():
        if len(members) < 2:
            continue
        name = f"table{len(tables)}"
        tables[name] = {k: v for k, v in specs[members[0]]["law"].items() if k != "type"}
        for k in members:
            specs[k]["law"] = {"type": "table_ref", "name": name}
    return tables


def _uniform_profile_spec(name: str, profile: Any) -> dict:
    """A profile as the core's uniform-grid spec ``{s0, spacing, values}``: ``s`` [m]
    finite, strictly increasing, within ±1e6; ``z`` [m] finite, within ±1; 4 to 1e7
    samples."""
    if not (hasattr(profile, "s") and hasattr(profile, "z")):
        raise InvalidParameterError(
            f"{name}: must have arrays `s` [m] and `z` [m], got {type(profile).__name__}"
        )
    s = finite_array(f"{name}.s", profile.s, "m", low=-MAX_COORDINATE, high=MAX_COORDINATE)
    z = finite_array(f"{name}.z", profile.z, "m", low=-MAX_PROFILE_VALUE, high=MAX_PROFILE_VALUE)
    if s.ndim != 1 or s.shape != z.shape or s.size < 4:
        raise InvalidParameterError(
            f"{name}: s and z must be 1-D of equal length >= 4, got {s.shape} and {z.shape}"
        )
    if s.size > MAX_PROFILE_POINTS:
        raise InvalidParameterError(
            f"{name}: {s.size} samples: must be at most {MAX_PROFILE_POINTS} (resample it "
            "coarser, e.g. profile.resampled(spacing))"
        )
    if not np.all(np.diff(s) > 0):
        raise InvalidParameterError(f"{name}: s must be strictly increasing [m]")
    spacing = (s[-1] - s[0]) / (s.size - 1)
    if not np.allclose(np.diff(s), spacing, rtol=1e-9, atol=0.0):
        grid = s[0] + spacing * np.arange(s.size)
        z = np.interp(grid, s, z)
    return {"s0": float(s[0]), "spacing": float(spacing), "values": z.tolist()}


@dataclass(frozen=True)
class Magnet:
    """A levitation magnet on a body, acting against a rail; the pole face is split into
    ``n_segments`` equal parts along ``axis``, each carrying 1/N of ``law`` at its centre.

    Attributes
    ----------
    name, body, rail : str
        Unique name, carrying body, rail.
    position : 3 floats
        Pole-face centre in body coordinates [m]; also the gap sensor point.
    law : EmPmLaw, LinearLaw or ForceTable
        Force law of the whole magnet (lift, guidance and flux linkage).
    length : float
        Pole-face length [m], within [0, 10]; default 0.15.
    n_segments : int
        Segments of the pole face, within [1, :data:`MAX_SEGMENTS` = 1000] (the cost of a
        step grows with them); default 3.
    axis : 3 floats
        Direction of the pole length in body coordinates; default (1, 0, 0).
    driver : CurrentDriver or VoltageCoil
        The coil and what drives it: an ideal current driver (default 500 rad/s, ±10 A) or
        a voltage-driven coil (its inductance and back-EMF from the law's flux linkage).
    controller : PdController, StateFeedbackController or None
        Gap controller; default None (command 0).
    initial_current : float
        Coil current at t = 0 [A], within ±1e5; default 0.
    sensor_body : str or None
        Body carrying the controller's gap sensor; default None (the magnet's own pole-face
        centre). With a secondary suspension the sensor may sit on the car body.
    sensor_position : 3 floats
        Sensor point in ``sensor_body`` coordinates [m]; used with ``sensor_body`` only (a
        position set without it is ignored: warned about, or refused where
        ``maglev.warnings`` is missing); default (0, 0, 0).
    """

    name: str
    body: str
    rail: str
    position: Vector
    law: EmPmLaw | LinearLaw | ForceTable
    length: float = 0.15
    n_segments: int = 3
    axis: Vector = (1.0, 0.0, 0.0)
    driver: CurrentDriver | VoltageCoil = field(default_factory=CurrentDriver)
    controller: Controller | None = None
    initial_current: float = 0.0
    sensor_body: str | None = None
    sensor_position: Vector = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        path = f"magnets[{label('Magnet.name', self.name)}]"
        label(f"{path}.body", self.body)
        label(f"{path}.rail", self.rail)
        if not isinstance(self.law, EmPmLaw | LinearLaw | ForceTable):
            raise TypeError(
                f"{path}.law = {self.law!r}: must be an EmPmLaw, LinearLaw or ForceTable"
            )
        if not isinstance(self.driver, CurrentDriver | VoltageCoil):
            raise TypeError(
                f"{path}.driver = {self.driver!r}: must be a CurrentDriver or VoltageCoil"
            )
        if self.controller is not None and not isinstance(
            self.controller, PdController | StateFeedbackController
        ):
            raise TypeError(
                f"{path}.controller = {self.controller!r}: must be a PdController, "
                "StateFeedbackController or None"
            )
        _set(
            self,
            "length",
            non_negative(f"{path}.length", self.length, "m", high=MAX_POLE_LENGTH),
        )
        _set(
            self,
            "initial_current",
            finite(f"{path}.initial_current", self.initial_current, "A", magnitude=MAX_CURRENT),
        )
        _set(self, "position", _vector(f"{path}.position", self.position, 3, "m"))
        _set(self, "axis", _axis(f"{path}.axis", self.axis))
        if isinstance(self.n_segments, bool) or not isinstance(self.n_segments, int | np.integer):
            raise TypeError(f"{path}.n_segments = {self.n_segments!r}: must be an integer")
        optional_label(f"{path}.sensor_body", self.sensor_body)
        _set(
            self,
            "sensor_position",
            _vector(f"{path}.sensor_position", self.sensor_position, 3, "m"),
        )
        if self.sensor_body is None and any(c != 0.0 for c in self.sensor_position):
            ignored(
                f"{path}.sensor_position",
                self.sensor_position,
                "without sensor_body the gap sensor sits at the pole-face centre",
            )

    def spec(self) -> dict:
        """The magnet as the core's ``MagnetSpec`` dict; the number of segments is checked
        here (within [1, MAX_SEGMENTS])."""
        count(f"magnets[{self.name}].n_segments", self.n_segments, 1, MAX_SEGMENTS)
        return {
            "name": self.name,
            "body": self.body,
            "rail": self.rail,
            "position": _floats(self.position),
            "axis": _floats(self.axis),
            "length": float(self.length),
            "n_segments": int(self.n_segments),
            "law": self.law.spec(),
            "coil": self.driver.spec(),
            "controller": None if self.controller is None else self.controller.spec(),
            "initial_current": float(self.initial_current),
            "sensor": None
            if self.sensor_body is None
            else {
                "body": self.sensor_body,
                "position": _floats(self.sensor_position),
            },
        }


@dataclass(frozen=True)
class GapStop:
    """A unilateral stop along a rail's gap normal at a point on a body: a landing skid
    beyond ``landing_gap`` and/or the magnet touching the rail below ``stuck_gap``, as a
    stiff one-sided spring-damper (it pushes, never pulls).

    Attributes
    ----------
    name, body, rail : str
        Unique name, carrying body, rail.
    position : 3 floats
        Stop point in body coordinates [m].
    landing_gap : float or None
        Gap where the skid touches down [m], within ±1; default None.
    stuck_gap : float or None
        Gap where the magnet touches the rail [m], within ±1 and < ``landing_gap``;
        default None. At least one of the two must be set (a stop with neither never acts).
    stiffness : float
        Contact stiffness [N/m], within (0, 1e12]; default 1e7.
    damping : float
        Contact damping [N·s/m], within [0, 1e10]; default 5e4.
    """

    name: str
    body: str
    rail: str
    position: Vector
    landing_gap: float | None = None
    stuck_gap: float | None = None
    stiffness: float = 1.0e7
    damping: float = 5.0e4

    def __post_init__(self) -> None:
        path = f"stops[{label('GapStop.name', self.name)}]"
        label(f"{path}.body", self.body)
        label(f"{path}.rail", self.rail)
        _set(self, "position", _vector(f"{path}.position", self.position, 3, "m"))
        for attr in ("landing_gap", "stuck_gap"):
            value = getattr(self, attr)
            if value is not None:
                _set(self, attr, finite(f"{path}.{attr}", value, "m", magnitude=MAX_GAP))
        if self.landing_gap is None and self.stuck_gap is None:
            raise InvalidParameterError(
                f"{path}.landing_gap = None and {path}.stuck_gap = None: set at least one "
                "(a stop with neither never acts)"
            )
        if (
            self.landing_gap is not None
            and self.stuck_gap is not None
            and not self.stuck_gap < self.landing_gap
        ):
            raise InvalidParameterError(
                f"{path}.stuck_gap = {self.stuck_gap}: must be < landing_gap = "
                f"{self.landing_gap} [m]"
            )
        _set(
            self,
            "stiffness",
            positive(f"{path}.stiffness", self.stiffness, "N/m", high=MAX_STIFFNESS),
        )
        _set(self, "damping", _damping(f"{path}.damping", self.damping, "N·s/m"))

    def spec(self) -> dict:
        """The stop as the core's ``StopSpec`` dict."""
        return {
            "name": self.name,
            "body": self.body,
            "rail": self.rail,
            "position": _floats(self.position),
            "landing_gap": self.landing_gap,
            "stuck_gap": self.stuck_gap,
            "stiffness": float(self.stiffness),
            "damping": float(self.damping),
        }


@dataclass
class ModelBuilder:
    """Collects bodies, markers, force elements, rails, magnets and stops; :meth:`build`
    compiles them.

    Attributes
    ----------
    gravity : 3 floats
        Gravity in the world frame [m/s²]; default (0, 0, −9.80665).
    guideway : maglev.guideway.Alignment or None
        The curved guideway that :class:`TrackFrame` s and :class:`TrackRail` s follow
        (written as the spec's ``"guideway"`` key); default None (no alignment: straight,
        world-fixed :class:`Rail` s only).
    bodies : list of Body and TrackFrame
        In the order added.
    rails : list of Rail and TrackRail
        In the order added.
    spans : list of maglev.guideway.Spans
        Rows of flexible spans along :attr:`guideway` (written into the spec's
        ``"guideway"``), in the order added; default none (a rigid guideway).
    """

    gravity: Vector = (0.0, 0.0, -9.80665)
    bodies: list[Body | TrackFrame] = field(default_factory=list)
    rails: list[Rail | TrackRail] = field(default_factory=list)
    magnets: list[Magnet] = field(default_factory=list)
    stops: list[GapStop] = field(default_factory=list)
    markers: list[Marker] = field(default_factory=list)
    elements: list[Element] = field(default_factory=list)
    guideway: Alignment | None = None
    spans: list[Spans] = field(default_factory=list)

    def add(
        self,
        *elements: Body
        | TrackFrame
        | Rail
        | TrackRail
        | Magnet
        | GapStop
        | Marker
        | Element
        | Spans,
    ) -> ModelBuilder:
        """Adds elements (of any kind); returns the builder for chaining. Set the
        alignment through :attr:`guideway`."""
        for e in elements:
            match e:
                case Body() | TrackFrame():
                    self.bodies.append(e)
                case Rail() | TrackRail():
                    self.rails.append(e)
                case Magnet():
                    self.magnets.append(e)
                case GapStop():
                    self.stops.append(e)
                case Marker():
                    self.markers.append(e)
                case Spans():
                    self.spans.append(e)
                case (
                    Spring()
                    | Bushing()
                    | AirSpring()
                    | TorsionSpring()
                    | EndStop()
                    | ExternalForce()
                ):
                    self.elements.append(e)
                case _:
                    raise TypeError(f"cannot add {type(e).__name__} to a model")
        return self

    def spec(self) -> dict:
        """The model as the plain dict the core reads (``ModelSpec``); the ``"guideway"``
        key only when :attr:`guideway` is set.

        Every element is of its list's kind and every number in the spec is a finite
        Python number (NumPy scalars are converted), else the error names its path, e.g.
        ``bodies[car].mass``.
        """
        gravity = _vector("gravity", self.gravity, 3, "m/s²", MAX_GRAVITY)
        lists = {}
        for kind, items, types in (
            ("bodies", self.bodies, Body | TrackFrame),
            ("rails", self.rails, Rail | TrackRail),
            ("magnets", self.magnets, Magnet),
            ("stops", self.stops, GapStop),
            ("markers", self.markers, Marker),
            ("elements", self.elements, _ELEMENT_TYPES),
        ):
            if isinstance(items, str) or not isinstance(items, Sequence):
                raise TypeError(f"ModelBuilder.{kind}: must be a list, got {type(items).__name__}")
            for k, e in enumerate(items):
                if not isinstance(e, types):
                    raise TypeError(
                        f"ModelBuilder.{kind}[{k}]: {type(e).__name__} is not a {kind[:-1]} "
                        "(use ModelBuilder.add)"
                    )
            lists[kind] = [e.spec() for e in items]
        out = {"gravity": list(gravity), **lists}
        tables = _shared_tables(self.magnets, out["magnets"])
        if tables:
            out["tables"] = tables
        guideway = _as_alignment(self.guideway)
        for k, e in enumerate(self.spans):
            if not isinstance(e, Spans):
                raise TypeError(
                    f"ModelBuilder.spans[{k}]: {type(e).__name__} is not a Spans "
                    "(use ModelBuilder.add)"
                )
        if guideway is not None:
            out["guideway"] = guideway.spec()
            if self.spans:
                out["guideway"]["spans"] = [e.spec() for e in self.spans]
        elif self.spans:
            raise InvalidParameterError(
                f"ModelBuilder.guideway = None: must be an alignment when the builder has "
                f"flexible spans ({self.spans[0].name!r}, …), which lie along it"
            )
        out = plain(out)
        _check_numbers(out, "")
        return out

    def to_json(self) -> str:
        """The spec as JSON (what :meth:`build` sends to the core)."""
        return json.dumps(self.spec(), allow_nan=False)

    def build(self) -> Model:
        """Validates the model and returns it compiled by the core.

        Raises
        ------
        maglev.InvalidParameterError, maglev.ModelError
            Naming the offending element and the allowed range (e.g. a model without a
            :class:`Body`, a marker on an unknown body, an element naming an unknown marker,
            a duplicate name, a :class:`TrackFrame` or :class:`TrackRail` without a
            :attr:`guideway`).
        """
        if not any(isinstance(b, Body) for b in self.bodies):
            raise ModelError(
                "ModelBuilder.bodies: the model has no Body (add at least one maglev.Body; a "
                "TrackFrame has no mass and no state)"
            )
        if self.guideway is None:
            for kind, items in (("bodies", self.bodies), ("rails", self.rails)):
                for e in items:
                    if isinstance(e, TrackFrame | TrackRail):
                        raise ModelError(
                            f"{kind}[{e.name}]: a {type(e).__name__} follows the guideway, "
                            "but ModelBuilder.guideway is None (set it to a "
                            "maglev.guideway.Alignment)"
                        )
        return Model.from_json(self.to_json())


_ELEMENT_TYPES = (Spring, Bushing, AirSpring, TorsionSpring, EndStop, ExternalForce)


def _check_numbers(value, path: str) -> None:
    """Raises InvalidParameterError naming the first non-finite number of a spec by its path
    (``bodies[car].mass``: list items with a ``name`` by that name, others by index)."""
    if isinstance(value, float):
        if not math.isfinite(value):
            raise refuse(path or "spec", value, "finite")
    elif isinstance(value, dict):
        for key, item in value.items():
            _check_numbers(item, f"{path}.{key}" if path else str(key))
    elif isinstance(value, list):
        if value and isinstance(value[0], int | float):
            try:
                if all(map(math.isfinite, value)):  # a long list of numbers, at C speed
                    return
            except TypeError:
                pass
        for k, item in enumerate(value):
            key = item.get("name") if isinstance(item, dict) else None
            _check_numbers(item, f"{path}[{key if isinstance(key, str) else k}]")


__all__ = [
    "StateFeedbackController",
    "VoltageCoil",
    "AirSpring",
    "Body",
    "Bushing",
    "CurrentDriver",
    "Element",
    "EmPmLaw",
    "EndStop",
    "ExternalForce",
    "FixedJoint",
    "FreeJoint",
    "GapStop",
    "Joint",
    "LinearLaw",
    "Magnet",
    "Marker",
    "ModelBuilder",
    "PdController",
    "PrismaticJoint",
    "Rail",
    "RevoluteJoint",
    "Spring",
    "TorsionSpring",
    "TrackFrame",
    "TrackRail",
    "box_inertia",
]
