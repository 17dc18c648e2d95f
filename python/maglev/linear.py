"""Equilibrium (trim), numerical linearisation and a stability verdict of a whole model.

The state of a compiled :class:`maglev.Model` is ``y = [q | v | x]``: joint coordinates
``q`` (a free joint has 7: position [m] and a unit quaternion), joint velocities ``v`` (a
free joint has 6: angular velocity [rad/s] and origin velocity [m/s], body axes) and the
element states ``x`` (coil currents [A], …). ``q`` has more entries than degrees of freedom,
so the linearisation works in *minimal coordinates*

    z = [δq (nv entries) | v (nv) | x],

where a free joint's ``δq`` is ``[δp (3) [m], joint frame; δθ (3) [rad], body axes]`` with
``p = p0 + δp`` and ``q = q0 ⊗ exp(δθ/2)``, and a prismatic or revolute joint's ``δq`` is
the change of its coordinate [m or rad]. :func:`to_state` and :func:`to_minimal` map between
``z`` and ``y`` about a reference state ``y0``.

:func:`equilibrium` finds the positions and element states at which every acceleration and
every element-state rate vanishes with ``v = 0`` (a trim); :func:`linearise` gives the
matrix ``A = ∂ż/∂z`` about such an equilibrium — the closed loop of all mechanical, coil and
controller states — with its eigenvalues, and :meth:`LinearModel.verdict` a stability
verdict. The linearisation is about an *equilibrium* (zero velocity): there the position
rows are exact (``δṗ = R0 δv_lin``, ``δθ̇ = δω``, ``δq̇ = δv``) and only the velocity and
element-state rows need finite differences; :func:`linearise` refuses a state with
non-zero velocities.

Units are SI throughout; eigenvalues are in 1/s (rad/s for the imaginary parts).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.optimize

from maglev._maglev import InvalidParameterError, MaglevError, Model
from maglev.result import quaternion_to_matrix

__all__ = [
    "CriticalMode",
    "Equilibrium",
    "EquilibriumError",
    "LinearModel",
    "Stability",
    "equilibrium",
    "linearise",
    "minimal_names",
    "to_minimal",
    "to_state",
]


_NEUTRAL_COLUMN = 1e-10
"""Jacobian columns of :func:`equilibrium` below this fraction of the largest are zeroed."""


class EquilibriumError(MaglevError, RuntimeError):
    """No equilibrium was found: the residual stayed above the tolerance."""


# --------------------------------------------------------------------------------------------
# layout and coordinate maps
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class _Layout:
    """Offsets of a model's state: q in y[0:nq], v in y[nq:nq+nv], x in y[nq+nv:]."""

    joints: tuple[dict, ...]
    nq: int
    nv: int
    nx: int

    @property
    def n_minimal(self) -> int:
        return 2 * self.nv + self.nx


def _layout(model: Model) -> _Layout:
    joints = tuple(dict(j) for j in model.joint_layout)
    nq = sum(int(j["nq"]) for j in joints)
    nv = sum(int(j["nv"]) for j in joints)
    nx = int(model.n_state) - nq - nv
    if nx < 0:
        raise MaglevError(
            f"model.joint_layout needs {nq} + {nv} joint states but the model has only "
            f"{model.n_state}"
        )
    return _Layout(joints, nq, nv, nx)


def _state(model: Model, y, name: str = "y") -> np.ndarray:
    y = np.array(y, dtype=float)
    if y.shape != (model.n_state,):
        raise InvalidParameterError(
            f"{name} must be a state vector of length model.n_state = {model.n_state}, "
            f"got shape {y.shape}"
        )
    if not np.all(np.isfinite(y)):
        raise InvalidParameterError(f"{name} must be finite")
    return y


def _qmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product a ⊗ b of quaternions [w, x, y, z]."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ]
    )


def _qexp(theta: np.ndarray) -> np.ndarray:
    """exp(θ/2): the unit quaternion of the rotation vector θ [rad]."""
    angle = float(np.linalg.norm(theta))
    if angle < 1e-8:  # series to O(θ³), exact in double precision here
        return np.array([1.0 - angle * angle / 8.0, *(0.5 - angle * angle / 48.0) * theta])
    return np.array([np.cos(0.5 * angle), *(np.sin(0.5 * angle) / angle) * theta])


def _qlog(q: np.ndarray) -> np.ndarray:
    """The rotation vector θ [rad] with exp(θ/2) = ±q (the one with |θ| ≤ π)."""
    q = q / np.linalg.norm(q)
    if q[0] < 0.0:
        q = -q
    s = float(np.linalg.norm(q[1:]))
    if s < 1e-8:
        return 2.0 * q[1:] / q[0]
    return 2.0 * np.arctan2(s, q[0]) / s * q[1:]


def _rotation(q: np.ndarray) -> np.ndarray:
    """Rotation matrix of the quaternion q [w, x, y, z] (normalised first)."""
    return quaternion_to_matrix(q)


def minimal_names(model: Model) -> list[str]:
    """Names of the minimal coordinates ``z = [δq | v | x]`` of ``model``.

    A free joint of body ``car`` gives ``car.dx, car.dy, car.dz`` [m] and
    ``car.dθx, car.dθy, car.dθz`` [rad]; a prismatic joint ``car.ds`` [m]; a revolute joint
    ``car.dangle`` [rad]. The velocities and element states keep their state names
    (``car.wx``, …, ``car.vz``, ``front_left.current``).
    """
    lay = _layout(model)
    state = list(model.state_names)
    dq = [""] * lay.nv
    for j in lay.joints:
        qo, vo, body = int(j["q_offset"]), int(j["v_offset"]), str(j["body"])
        if j["type"] == "free":
            for k, c in enumerate(("dx", "dy", "dz", "dθx", "dθy", "dθz")):
                dq[vo + k] = f"{body}.{c}"
        elif int(j["nv"]) == 1:
            name = state[qo]
            prefix, _, coord = name.rpartition(".")
            dq[vo] = f"{prefix or body}.d{coord}"
    return dq + state[lay.nq :]


def to_state(model: Model, y0, z) -> np.ndarray:
    """The state ``y`` of minimal coordinates ``z`` about the reference state ``y0``.

    Parameters
    ----------
    model : maglev.Model
        The compiled model.
    y0 : array, shape (n_state,)
        Reference state; its joint coordinates are the origin of ``δq``.
    z : array, shape (2 nv + nx,)
        ``[δq | v | x]`` (see the module docstring for units and frames).

    Returns
    -------
    numpy.ndarray, shape (n_state,)
        ``[q0 ⊕ δq | v | x]`` with unit quaternions.
    """
    lay = _layout(model)
    y0 = _state(model, y0, "y0")
    z = np.asarray(z, dtype=float)
    if z.shape != (lay.n_minimal,):
        raise InvalidParameterError(
            f"z must have length 2·nv + nx = {lay.n_minimal}, got shape {z.shape}"
        )
    y = y0.copy()
    nq, nv = lay.nq, lay.nv
    for j in lay.joints:
        qo, vo = int(j["q_offset"]), int(j["v_offset"])
        if j["type"] == "free":
            y[qo : qo + 3] = y0[qo : qo + 3] + z[vo : vo + 3]
            quat = _qmul(y0[qo + 3 : qo + 7], _qexp(z[vo + 3 : vo + 6]))
            y[qo + 3 : qo + 7] = quat / np.linalg.norm(quat)
        elif int(j["nv"]) == 1:
            y[qo] = y0[qo] + z[vo]
    y[nq : nq + nv] = z[nv : 2 * nv]
    y[nq + nv :] = z[2 * nv :]
    return y


def to_minimal(model: Model, y0, y) -> np.ndarray:
    """The minimal coordinates ``z = [δq | v | x]`` of state ``y`` about ``y0`` (the inverse
    of :func:`to_state`; a free joint's ``δθ`` is the rotation vector of ``q0* ⊗ q``, length
    ≤ π)."""
    lay = _layout(model)
    y0 = _state(model, y0, "y0")
    y = _state(model, y, "y")
    z = np.empty(lay.n_minimal)
    nq, nv = lay.nq, lay.nv
    for j in lay.joints:
        qo, vo = int(j["q_offset"]), int(j["v_offset"])
        if j["type"] == "free":
            z[vo : vo + 3] = y[qo : qo + 3] - y0[qo : qo + 3]
            q0 = y0[qo + 3 : qo + 7] / np.linalg.norm(y0[qo + 3 : qo + 7])
            conj = q0 * np.array([1.0, -1.0, -1.0, -1.0])
            z[vo + 3 : vo + 6] = _qlog(_qmul(conj, y[qo + 3 : qo + 7]))
        elif int(j["nv"]) == 1:
            z[vo] = y[qo] - y0[qo]
    z[nv : 2 * nv] = y[nq : nq + nv]
    z[2 * nv :] = y[nq + nv :]
    return z


def _position_rows(lay: _Layout, y0: np.ndarray) -> np.ndarray:
    """∂(δq̇)/∂v at v = 0, shape (nv, nv): δṗ = R0 δv_lin, δθ̇ = δω, 1-DOF δq̇ = δv."""
    t = np.zeros((lay.nv, lay.nv))
    for j in lay.joints:
        qo, vo = int(j["q_offset"]), int(j["v_offset"])
        if j["type"] == "free":
            t[vo : vo + 3, vo + 3 : vo + 6] = _rotation(y0[qo + 3 : qo + 7])
            t[vo + 3 : vo + 6, vo : vo + 3] = np.eye(3)
        elif int(j["nv"]) == 1:
            t[vo, vo] = 1.0
    return t


# --------------------------------------------------------------------------------------------
# equilibrium
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Equilibrium:
    """A trimmed state found by :func:`equilibrium`.

    Attributes
    ----------
    y : numpy.ndarray, shape (n_state,)
        The equilibrium state (velocities exactly zero).
    residual : float
        Euclidean norm of ``[v̇ | ẋ]`` there [SI units per second: m/s², rad/s², A/s, …].
    success : bool
        Whether ``residual`` is at or below the tolerance asked for.
    message : str
        The solver's message.
    n_evaluations : int
        Calls of ``model.derivative`` made by the solver.
    """

    y: np.ndarray
    residual: float
    success: bool
    message: str = ""
    n_evaluations: int = 0


def _free_mask(model: Model, lay: _Layout, free: Sequence[str] | None) -> np.ndarray:
    """Boolean mask over [δq | x] of the unknowns the solver may move."""
    names = minimal_names(model)
    unknown_names = names[: lay.nv] + names[2 * lay.nv :]
    if free is None:
        return np.ones(len(unknown_names), dtype=bool)
    if isinstance(free, str):
        free = [free]
    index = {n: k for k, n in enumerate(unknown_names)}
    mask = np.zeros(len(unknown_names), dtype=bool)
    for n in free:
        if n not in index:
            raise InvalidParameterError(
                f"free: {n!r} is not a position coordinate or element state of the model; "
                f"allowed are {unknown_names}"
            )
        mask[index[n]] = True
    return mask


def equilibrium(
    model: Model,
    y_guess,
    t: float,
    mode_time: float | None = None,
    free: Sequence[str] | None = None,
    *,
    tol: float = 1e-8,
    check: bool = True,
) -> Equilibrium:
    """Positions and element states at which the model is at rest: ``v̇ = 0`` and ``ẋ = 0``
    with ``v = 0``.

    Solved by :func:`scipy.optimize.least_squares` (Levenberg–Marquardt, Jacobian by central
    differences, scaled by its column norms) in the minimal coordinates about ``y_guess``, so
    quaternions stay unit. Directions that nothing resists (a conveyor's x, y and yaw: zero
    columns of the Jacobian, up to 1e-10 of the largest) are not moved; with a level guess
    they stay exactly where the guess put them (a tilted guess may turn a little in yaw on
    its way to level, which is still an equilibrium).

    Start near the equilibrium. The residual is non-smooth where a stop engages and flat
    where a controller saturates: from the conveyor's rest on its landing stops (5 mm, the
    command clipped at +10 A) the solver stalls at a spurious minimum; from a guess between
    2 and 4.5 mm at 0 A (or ``ConveyorDesign.levitated_state``) it converges in a few
    hundred evaluations.

    Parameters
    ----------
    model : maglev.Model
        The compiled model.
    y_guess : array, shape (n_state,)
        Starting point (its velocities are ignored and set to zero).
    t : float
        Time [s] at which the model is evaluated (time-dependent inputs such as the gap
        reference are taken at ``t``).
    mode_time : float or None
        Time [s] deciding the discrete modes (controllers on for on_time ≤ mode_time <
        off_time); default ``t``.
    free : sequence of str or None
        Names (from :func:`minimal_names`) of the position coordinates (``car.dz``) and
        element states (``front_left.current``) the solver may move; the others stay at the
        guess. Default None: all of them.
    tol : float
        Largest acceptable residual norm of ``[v̇ | ẋ]`` [SI units per second]; default 1e-8.
    check : bool
        Raise :class:`EquilibriumError` when the residual stays above ``tol``; default True.
        With False the result is returned with ``success=False``.

    Returns
    -------
    Equilibrium

    Raises
    ------
    EquilibriumError
        If ``check`` and no state with a residual ≤ ``tol`` was found (e.g. a free body under
        gravity with nothing to hold it).
    """
    lay = _layout(model)
    y0 = _state(model, y_guess, "y_guess")
    y0[lay.nq : lay.nq + lay.nv] = 0.0
    mask = _free_mask(model, lay, free)
    nv, nq = lay.nv, lay.nq
    count = [0]

    def unknowns_to_z(u: np.ndarray) -> np.ndarray:
        base = np.concatenate([np.zeros(nv), y0[nq + nv :]])
        base[mask] = base[mask] + u
        return np.concatenate([base[:nv], np.zeros(nv), base[nv:]])

    def residual(u: np.ndarray) -> np.ndarray:
        count[0] += 1
        y = to_state(model, y0, unknowns_to_z(u))
        dy = np.asarray(model.derivative(t, y, mode_time, continuous_sampling=True), dtype=float)
        return dy[nq:]

    base_values = np.concatenate([np.zeros(nv), y0[nq + nv :]])[mask]

    def jacobian(u: np.ndarray) -> np.ndarray:
        h = 1e-6 * np.maximum(1.0, np.abs(base_values + u))
        jac = np.empty((nv + lay.nx, u.size))
        for k in range(u.size):
            up = u.copy()
            um = u.copy()
            up[k] += h[k]
            um[k] -= h[k]
            jac[:, k] = (residual(up) - residual(um)) / (2.0 * h[k])
        # A neutral direction (x, y, yaw of a conveyor) has a column that is zero up to
        # round-off or second-order terms; left in, the column scaling would turn it into a
        # huge step. Treat it as exactly zero so the coordinate stays at the guess.
        norms = np.linalg.norm(jac, axis=0)
        jac[:, norms <= _NEUTRAL_COLUMN * max(float(norms.max(initial=0.0)), 1e-300)] = 0.0
        return jac

    u = np.zeros(int(mask.sum()))
    message = "nothing free to move"
    if u.size:
        sol = scipy.optimize.least_squares(
            residual,
            u,
            jac=jacobian,
            method="lm",
            x_scale="jac",
            ftol=1e-15,
            xtol=1e-15,
            gtol=1e-15,
            max_nfev=100 * (u.size + 1),
        )
        u, message = sol.x, str(sol.message)
    r = residual(u)
    norm = float(np.linalg.norm(r))
    success = bool(np.isfinite(norm) and norm <= tol)
    if check and not success:
        names = minimal_names(model)
        eq_names = names[nv : 2 * nv] + names[2 * nv :]
        worst = eq_names[int(np.nanargmax(np.abs(r)))] if np.any(np.isfinite(r)) else "?"
        raise EquilibriumError(
            f"equilibrium: no state at rest found near the guess at t = {t} s "
            f"(mode_time = {mode_time}): residual |[v̇, ẋ]| = {norm:.3g} > tol = {tol:g} "
            f"[SI/s], largest in the rate of {worst}; solver: {message}"
        )
    return Equilibrium(
        y=to_state(model, y0, unknowns_to_z(u)),
        residual=norm,
        success=success,
        message=message,
        n_evaluations=count[0],
    )


# --------------------------------------------------------------------------------------------
# linearisation and stability
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class CriticalMode:
    """The least stable non-neutral mode.

    Attributes
    ----------
    eigenvalue : complex
        Its eigenvalue [1/s].
    names : tuple of str
        The minimal coordinates with the largest magnitudes in its eigenvector (up to three,
        largest first). Entries are compared in their SI units (m, rad, m/s, rad/s, A, …), so
        coil currents, which move by amperes per millimetre of gap, often lead.
    positions : tuple of str
        The same over the position coordinates ``δq`` only (m and rad): the mode's shape,
        e.g. ``("conveyor.dθy",)`` for pitch.
    """

    eigenvalue: complex
    names: tuple[str, ...]
    positions: tuple[str, ...] = ()

    @property
    def dominant(self) -> tuple[str, ...]:
        """Alias of :attr:`names`."""
        return self.names

    @property
    def frequency(self) -> float:
        """Damped natural frequency ``|Im λ| / 2π`` [Hz]."""
        return abs(self.eigenvalue.imag) / (2.0 * np.pi)

    @property
    def damping_ratio(self) -> float:
        """``−Re λ / |λ|`` (dimensionless; negative for a growing mode)."""
        size = abs(self.eigenvalue)
        return -self.eigenvalue.real / size if size > 0.0 else 0.0


@dataclass(frozen=True)
class Stability:
    """Stability verdict of a linearised model (:meth:`LinearModel.verdict`).

    Attributes
    ----------
    stable : bool
        True when every non-neutral eigenvalue has a real part below ``−tol · scale``
        (asymptotically stable apart from the neutral rigid-body modes).
    max_real : float
        Largest real part over the non-neutral eigenvalues [1/s] (−inf if there are none).
    n_neutral : int
        Eigenvalues with ``|λ| < tol · scale`` (rigid-body modes of coordinates that nothing
        resists, e.g. a conveyor's x, y, yaw and their rates).
    marginal : bool
        True when ``|max_real| ≤ tol · scale``: the linearisation cannot decide (e.g. an
        undamped oscillator).
    critical : CriticalMode or None
        The non-neutral eigenvalue with the largest real part and the coordinates dominating
        its eigenvector; None if all eigenvalues are neutral.
    scale : float
        ``max(1, max |λ|)`` [1/s], the yardstick of ``tol``.
    """

    stable: bool
    max_real: float
    n_neutral: int
    marginal: bool
    critical: CriticalMode | None
    scale: float

    def __str__(self) -> str:
        verdict = "stable" if self.stable else ("marginal" if self.marginal else "UNSTABLE")
        crit = ""
        if self.critical is not None:
            shape = ", ".join(self.critical.positions or self.critical.names)
            crit = f"; critical λ = {self.critical.eigenvalue:.6g} 1/s ({shape})"
        return (
            f"{verdict}: max Re λ = {self.max_real:.6g} 1/s over the non-neutral modes, "
            f"{self.n_neutral} neutral{crit}"
        )


@dataclass(frozen=True)
class LinearModel:
    """The linearisation ``δż = A δz`` of a model about an equilibrium, in minimal
    coordinates ``z = [δq | v | x]``.

    Attributes
    ----------
    a : numpy.ndarray, shape (n, n)
        The system matrix [1/s in consistent SI units].
    names : list of str
        Name of each minimal coordinate (:func:`minimal_names`).
    eigenvalues : numpy.ndarray of complex, shape (n,)
        Eigenvalues of ``a`` [1/s], sorted by real part, then imaginary part.
    eigenvectors : numpy.ndarray of complex, shape (n, n)
        Unit eigenvectors, column k belonging to ``eigenvalues[k]``.
    y_eq : numpy.ndarray, shape (n_state,)
        The equilibrium state linearised about.
    t, mode_time : float, float or None
        Time [s] and mode time [s] of the linearisation.
    n_positions : int
        Number of position coordinates ``δq`` (= number of velocities, nv): ``z[:nv]`` are
        positions, ``z[nv:2 nv]`` velocities, the rest element states.
    """

    a: np.ndarray
    names: list[str]
    eigenvalues: np.ndarray
    eigenvectors: np.ndarray
    y_eq: np.ndarray
    t: float
    mode_time: float | None = None
    n_positions: int = 0

    def index(self, name: str) -> int:
        """Position of the minimal coordinate ``name`` in ``names``."""
        try:
            return self.names.index(name)
        except ValueError:
            raise KeyError(f"{name!r} is not a minimal coordinate; have {self.names}") from None

    def verdict(self, tol: float = 1e-6) -> Stability:
        """Stability of the equilibrium.

        Parameters
        ----------
        tol : float
            Relative threshold (dimensionless); default 1e-6. Eigenvalues with
            ``|λ| < tol · scale`` count as neutral, where ``scale = max(1, max |λ|)`` [1/s];
            the rest decide the verdict.

        Returns
        -------
        Stability
        """
        tol = float(tol)
        if not tol > 0.0:
            raise InvalidParameterError(f"tol = {tol}: must be > 0 (dimensionless)")
        lam = self.eigenvalues
        scale = max(1.0, float(np.max(np.abs(lam)))) if lam.size else 1.0
        neutral = np.abs(lam) < tol * scale
        active = np.flatnonzero(~neutral)
        if active.size == 0:
            return Stability(True, -np.inf, int(neutral.sum()), False, None, scale)
        k = int(active[np.argmax(lam[active].real)])
        max_real = float(lam[k].real)
        vec = np.abs(self.eigenvectors[:, k])
        top = np.argsort(-vec, kind="stable")[: min(3, vec.size)]
        pos = vec[: self.n_positions]
        floor = 1e-6 * float(pos.max(initial=0.0))
        top_pos = [i for i in np.argsort(-pos, kind="stable")[:3] if pos[i] > floor]
        critical = CriticalMode(
            complex(lam[k]),
            tuple(self.names[i] for i in top),
            tuple(self.names[i] for i in top_pos),
        )
        threshold = tol * scale
        return Stability(
            stable=max_real < -threshold,
            max_real=max_real,
            n_neutral=int(neutral.sum()),
            marginal=abs(max_real) <= threshold,
            critical=critical,
            scale=scale,
        )


def _eig(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues and unit right eigenvectors of ``a``, each vector checked.

    LAPACK's ``geev`` (OpenBLAS 0.3.31 here) returns some eigenvectors that are not
    eigenvectors at all (``|A v − λ v|`` of order 10⁻⁵ ``|A|``) for matrices like the
    conveyor's, whose neutral coordinates give exactly zero rows and columns and defective
    zero eigenvalues; the eigenvalues themselves are fine. A vector whose residual exceeds
    1e-10 ``|A|`` is replaced by the right singular vector of ``A − λ I`` with the smallest
    singular value (the eigenvector of a simple eigenvalue, to round-off).
    """
    lam, vec = np.linalg.eig(a)
    vec = vec.astype(complex)
    norm_a = max(float(np.linalg.norm(a)), 1e-300)
    eye = np.eye(a.shape[0])
    for k, value in enumerate(lam):
        v = vec[:, k]
        if np.linalg.norm(a @ v - value * v) > 1e-10 * norm_a * np.linalg.norm(v):
            _, _, vh = np.linalg.svd(a - value * eye)
            v = vh[-1].conj()
        vec[:, k] = v / np.linalg.norm(v)
    return lam, vec


def _steps(step, z0: np.ndarray) -> np.ndarray:
    n = z0.size
    if step is None:
        return 1e-6 * np.maximum(1.0, np.abs(z0))
    h = np.array(step, dtype=float)
    if h.ndim == 0:
        h = np.full(n, float(h))
    if h.shape != (n,) or not np.all(np.isfinite(h)) or np.any(h <= 0.0):
        raise InvalidParameterError(
            f"step must be a positive number or {n} positive numbers (units of each minimal "
            f"coordinate), got {step!r}"
        )
    return h


def linearise(
    model: Model,
    y_eq,
    t: float,
    mode_time: float | None = None,
    step=None,
    *,
    velocity_tol: float = 1e-6,
) -> LinearModel:
    """The linear model ``δż = A δz`` about the equilibrium ``y_eq``, in minimal coordinates.

    The position rows are exact at an equilibrium (``δṗ = R0 δv_lin`` for a free joint with
    ``R0`` body → joint frame, ``δθ̇ = δω``, ``δq̇ = δv`` for a 1-DOF joint); the velocity and
    element-state rows are central finite differences of ``model.derivative`` over every
    minimal coordinate. Electrical states (coil currents of current drivers and voltage
    coils) are states like any other. Sampled controllers are linearised in their continuous
    limit (``continuous_sampling``: the live command acts, T → 0) and their held outputs are
    left out of the coordinates; for the sampled loop itself see :mod:`maglev.digital`.

    Parameters
    ----------
    model : maglev.Model
        The compiled model.
    y_eq : array, shape (n_state,)
        An equilibrium state (e.g. :attr:`Equilibrium.y`); its velocities must be ~0.
    t : float
        Time [s] of the evaluation.
    mode_time : float or None
        Time [s] deciding the discrete modes (controllers on/off); default ``t``.
    step : float, array of floats or None
        Finite-difference step of each minimal coordinate (its SI unit: m, rad, m/s, A, …).
        Default ``1e-6 · max(1, |z_k|)``.
    velocity_tol : float
        Largest |v| entry [m/s or rad/s] accepted as "at rest"; default 1e-6.

    Returns
    -------
    LinearModel

    Raises
    ------
    maglev.InvalidParameterError
        If ``y_eq`` has the wrong length, is not finite, or is not at rest.
    """
    lay = _layout(model)
    y_eq = _state(model, y_eq, "y_eq")
    v = y_eq[lay.nq : lay.nq + lay.nv]
    if v.size and float(np.max(np.abs(v))) > velocity_tol:
        k = int(np.argmax(np.abs(v)))
        raise InvalidParameterError(
            f"y_eq: linearise works about an equilibrium at rest, but "
            f"{model.state_names[lay.nq + k]} = {v[k]:.3g} (|v| must be <= velocity_tol = "
            f"{velocity_tol:g} m/s or rad/s); trim it first with maglev.linear.equilibrium"
        )
    z0 = to_minimal(model, y_eq, y_eq)
    z0[: lay.nv] = 0.0
    n = lay.n_minimal
    h = _steps(step, z0)
    a = np.zeros((n, n))
    a[: lay.nv, lay.nv : 2 * lay.nv] = _position_rows(lay, y_eq)
    rows = slice(lay.nq, None)
    for k in range(n):
        zp = z0.copy()
        zm = z0.copy()
        zp[k] += h[k]
        zm[k] -= h[k]
        yp, ym = to_state(model, y_eq, zp), to_state(model, y_eq, zm)
        fp = np.asarray(model.derivative(t, yp, mode_time, continuous_sampling=True))[rows]
        fm = np.asarray(model.derivative(t, ym, mode_time, continuous_sampling=True))[rows]
        a[lay.nv :, k] = (fp - fm) / (2.0 * h[k])
    # A sampled controller's held outputs are discrete states: in the continuous limit
    # (T → 0) the controller acts on its live command, and the held states drop out.
    names = minimal_names(model)
    kinds = list(model.state_kinds)[lay.nq + lay.nv :]
    keep = list(range(2 * lay.nv)) + [2 * lay.nv + j for j, k in enumerate(kinds) if k != "held"]
    a = a[np.ix_(keep, keep)]
    names = [names[k] for k in keep]
    lam, vec = _eig(a)
    order = np.lexsort((lam.imag, lam.real))
    return LinearModel(
        a=a,
        names=names,
        eigenvalues=lam[order],
        eigenvectors=vec[:, order],
        y_eq=y_eq,
        t=float(t),
        mode_time=mode_time,
        n_positions=lay.nv,
    )
