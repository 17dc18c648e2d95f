"""Flexible guideway spans: a row of equal simply supported beams along the alignment, each
carried in the model's state by its first modes and loaded by every magnet segment on it,
and the closed forms that check them (natural frequencies, static deflections).

The core integrates, for span ``j`` over ``s ∈ [s_j, s_j + L]`` (``x = s − s_j``),

    w(x, t) = Σ_n sin(nπx/L) q_n(t)                      (downward deflection [m])
    M (q̈_n + 2ζω_n q̇_n + ω_n² q_n) = Σ_k F_k sin(nπx_k/L),   M = μL/2,
    ω_n = (nπ/L)² √(EI/μ),

with ``F_k`` the downward force of each load (a segment's attraction pulls the rail down).
A rail face on the spans moves down with them: under a face above the magnet the gap
shrinks by ``w``. See ``docs/guideway.md`` (flexible spans).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from maglev._validate import bounded, count, finite, label, positive

__all__ = [
    "MAX_SPAN_MODES",
    "MAX_SPANS",
    "Spans",
    "prescribed_deflection",
]

MAX_SPAN_MODES = 8
"""Most modes per span (as the core)."""

MAX_SPANS = 10_000
"""Most spans in one row (as the core)."""


@dataclass(frozen=True)
class Spans:
    """A row of ``count`` equal simply supported spans of length ``length`` from track
    coordinate ``first_support``; add it to a :class:`maglev.ModelBuilder` and name it in
    a :class:`maglev.TrackRail`'s ``spans`` (both rails of a girder may share one row).

    Attributes
    ----------
    name : str
        Unique name; the modal states are ``{name}.{j}.q{n}`` [m] and ``{name}.{j}.q{n}_rate``
        [m/s].
    first_support : float
        Track coordinate of the first support [m], on the alignment.
    length : float
        Span length L [m], > 0 (25 m is the reference guideway's).
    count : int
        Number of spans, in [1, 10 000]; the row must end on the alignment.
    bending_stiffness : float
        EI [N·m²], > 0.
    mass_per_length : float
        μ [kg/m], > 0.
    damping_ratio : float
        Modal damping ratio ζ, in [0, 1); default 0.02.
    modes : int
        Modes per span, in [1, 8]; default 3.
    """

    name: str
    first_support: float
    length: float
    count: int
    bending_stiffness: float
    mass_per_length: float
    damping_ratio: float = 0.02
    modes: int = 3

    def __post_init__(self) -> None:
        path = f"guideway.spans[{label('Spans.name', self.name)}]"
        finite(f"{path}.first_support", self.first_support, "m")
        positive(f"{path}.length", self.length, "m", high=1.0e4)
        count(f"{path}.count", self.count, 1, MAX_SPANS)
        positive(f"{path}.bending_stiffness", self.bending_stiffness, "N·m²", high=1.0e16)
        positive(f"{path}.mass_per_length", self.mass_per_length, "kg/m", high=1.0e8)
        bounded(f"{path}.damping_ratio", self.damping_ratio, "", 0.0, 1.0, high_open=True)
        count(f"{path}.modes", self.modes, 1, MAX_SPAN_MODES)

    @property
    def end(self) -> float:
        """Track coordinate where the last span ends [m]."""
        return self.first_support + self.length * self.count

    @property
    def supports(self) -> np.ndarray:
        """Track coordinates of the supports [m], ``count + 1`` of them."""
        return self.first_support + self.length * np.arange(self.count + 1)

    def frequencies(self) -> np.ndarray:
        """Natural frequencies of the modes [Hz]: ``(n²π/2L²)·√(EI/μ)``."""
        n = np.arange(1, self.modes + 1)
        wave = math.sqrt(self.bending_stiffness / self.mass_per_length)
        return n**2 * math.pi / (2.0 * self.length**2) * wave

    def uniform_load_deflection(self, load_per_length: float) -> float:
        """Static midspan deflection of one span under a uniform load [m]:
        ``5 q L⁴ / (384 EI)`` (the beam's, not the truncated modal series')."""
        return 5.0 * load_per_length * self.length**4 / (384.0 * self.bending_stiffness)

    def point_load_deflection(self, force: float) -> float:
        """Static midspan deflection under a force at midspan [m]: ``F L³ / (48 EI)``."""
        return force * self.length**3 / (48.0 * self.bending_stiffness)

    def locate(self, s) -> tuple[np.ndarray, np.ndarray]:
        """Span index (−1 off the row) and position in it [m] for track coordinates ``s``
        (an inner support belongs to the span after it, as in the core)."""
        s = np.asarray(s, dtype=float)
        along = s - self.first_support
        j = np.minimum(np.floor(along / self.length), self.count - 1)
        on = (along >= 0.0) & (along <= self.length * self.count)
        j = np.where(on, j, -1).astype(int)
        return j, np.where(on, along - np.maximum(j, 0) * self.length, 0.0)

    def modal_offsets(self, state_names) -> int:
        """Index of this row's first modal state in a model's ``state_names``."""
        names = list(state_names)
        key = f"{self.name}.0.q1"
        if key not in names:
            raise KeyError(f"{key} is not a state of the model (spans not in it?)")
        return names.index(key)

    @property
    def modal_mass(self) -> float:
        """Modal mass ``M = μL/2`` of every mode [kg]."""
        return 0.5 * self.mass_per_length * self.length

    def shapes(self, s) -> tuple[np.ndarray, np.ndarray]:
        """Span index (−1 off the row) and mode shapes ``sin(nπx/L)`` (m, modes) [-] at
        track coordinates ``s`` (m,) [m] (0 off the row)."""
        j, x = self.locate(np.atleast_1d(s))
        n = np.arange(1, self.modes + 1)
        phi = np.sin(np.outer(x, n) * math.pi / self.length)
        return j, np.where((j >= 0)[:, None], phi, 0.0)

    def static_coordinates(self, s, forces) -> np.ndarray:
        """The modal displacements (count, modes) [m] at rest under downward point forces
        ``forces`` [N] at ``s`` [m]: ``q_n = Σ F φ_n / (M ω_n²)`` per span."""
        j, phi = self.shapes(s)
        forces = np.broadcast_to(np.asarray(forces, dtype=float), j.shape)
        q = np.zeros((self.count, self.modes))
        np.add.at(q, j[j >= 0], forces[j >= 0, None] * phi[j >= 0])
        omega = 2.0 * math.pi * self.frequencies()
        return q / (self.modal_mass * omega**2)

    def deflection(self, state: np.ndarray, state_names, s) -> np.ndarray:
        """Downward deflection [m] at track coordinates ``s`` (m,) from states (n, n_state)
        of a run (``result.state``, ``result.state_names``): (n, m)."""
        state = np.atleast_2d(np.asarray(state, dtype=float))
        base = self.modal_offsets(state_names)
        j, phi = self.shapes(s)
        out = np.zeros((state.shape[0], len(j)))
        for k in np.flatnonzero(j >= 0):
            first = base + 2 * self.modes * j[k]
            out[:, k] = state[:, first : first + self.modes] @ phi[k]
        return out

    def midspan(self, state: np.ndarray, state_names) -> np.ndarray:
        """Midspan deflection of every span [m] (n, count) from states (n, n_state)."""
        mids = self.first_support + self.length * (np.arange(self.count) + 0.5)
        return self.deflection(state, state_names, mids)

    def spec(self) -> dict:
        """The row as the core's ``SpansSpec`` dict."""
        return {
            "name": self.name,
            "first_support": float(self.first_support),
            "length": float(self.length),
            "count": int(self.count),
            "bending_stiffness": float(self.bending_stiffness),
            "mass_per_length": float(self.mass_per_length),
            "damping_ratio": float(self.damping_ratio),
            "modes": int(self.modes),
        }


def prescribed_deflection(
    s, *, first_support: float, length: float, amplitude: float, count: int | None = None
) -> np.ndarray:
    """A prescribed deflection shape: each span sags by ``amplitude`` [m] at midspan as
    a half sine, ``w = amplitude·sin(π x / L)`` (downward), at track coordinates ``s`` [m]
    (0 before the first support and, with ``count``, after the last span). Add ``−w`` to
    a rail's vertical profile (the face of a rail above the magnet moves down) for a static
    deflected guideway instead of interactive spans.
    """
    s = np.asarray(s, dtype=float)
    positive("length", length, "m")
    finite("amplitude", amplitude, "m", magnitude=1.0)
    along = s - float(first_support)
    end = np.inf if count is None else count * length
    on = (along >= 0.0) & (along <= end)
    return np.where(on, amplitude * np.abs(np.sin(math.pi * along / length)), 0.0)
