"""Analysis helpers: statistics, PSDs, ISO 2631-1 ride comfort, Sperling index, history plots.

Everything works on plain NumPy arrays sampled at times ``t`` [s] (time along axis 0, so a
``Result`` channel such as ``result.gap`` (n, m) or ``result.acceleration`` (n, 3) can be
passed as it is), plus two conveniences that take a :class:`maglev.result.Result`:
:func:`ride_comfort` and :func:`plot_histories`. Units follow the data: the standard
deviation of a gap in m is in m, the PSD of an acceleration in m/s² is in (m/s²)²/Hz.

Statistics over a time window
    :func:`window`, :func:`std`, :func:`peak_to_peak`, :func:`rms`. Take the statistics of a
    running study after the start transient has died out (pass ``t_start``).

Spectra
    :func:`psd`: one-sided Welch power spectral density (``scipy.signal.welch``); needs
    uniformly sampled data.

Ride comfort, ISO 2631-1:1997
    The frequency weightings, built as analogue filters from the standard's own definition
    and parameter table in Annex A: a band limitation (second-order Butterworth high pass
    at f1 and low pass at f2),

        H_h(p) = 1 / (1 + √2 ω1/p + (ω1/p)²),      H_l(p) = 1 / (1 + √2 p/ω2 + (p/ω2)²),

    an acceleration–velocity transition

        H_t(p) = (1 + p/ω3) / (1 + p/(Q4 ω4) + (p/ω4)²),

    and an upward step

        H_s(p) = (1 + p/(Q5 ω5) + (p/ω5)²) / (1 + p/(Q6 ω6) + (p/ω6)²) · (ω5/ω6)²,

    with p = j 2π f and ω_i = 2π f_i; the weighting is H = H_h H_l H_t H_s (a factor whose
    frequencies the table leaves out is 1). See :data:`ISO2631_PARAMETERS`,
    :func:`iso2631_weighting` (analogue coefficients), :func:`iso2631_weight_magnitude`
    (|H(j 2π f)|), :func:`iso2631_filter` (the weighted time history), :func:`weighted_rms`
    (the frequency-weighted r.m.s. acceleration a_w of clause 6.1) and :func:`ride_comfort`
    (a_w per axis, the vibration total value a_v of clause 6.5 and the comfort reaction of
    Annex C, table in C.2.3; see :func:`comfort_reaction`).

Sperling ride index
    :func:`sperling_index`: W_z = 0.896 (Σ b³ F(f) / f)^(1/10) over the spectral lines of the
    record (b peak amplitude [cm/s²]); see the function for its frequency factor and caveats.

Figures
    :func:`plot_histories`: gap, force, current or body acceleration histories of one run or
    of several runs overlaid, like seed 002 Figs 12–14.
"""

from __future__ import annotations

import math
import numbers
import os
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from maglev._maglev import InvalidParameterError

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

    from maglev.result import Result

__all__ = [
    "COMFORT_REACTIONS",
    "ISO2631_PARAMETERS",
    "comfort_reaction",
    "iso2631_filter",
    "iso2631_weight_magnitude",
    "iso2631_weighting",
    "peak_to_peak",
    "plot_histories",
    "psd",
    "ride_comfort",
    "rms",
    "sperling_index",
    "std",
    "vibration_total_value",
    "weighted_rms",
    "window",
]

# ---- input checks ---------------------------------------------------------------------------


def _time(t: Any, name: str = "t") -> np.ndarray:
    """``t`` as a finite, non-decreasing 1-D float array with at least one sample."""
    try:
        ta = np.asarray(t, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidParameterError(f"{name} must be a 1-D array of times [s]") from exc
    if ta.ndim != 1 or ta.size == 0:
        raise InvalidParameterError(
            f"{name} must be a non-empty 1-D array of times [s], got shape {ta.shape}"
        )
    if not np.all(np.isfinite(ta)):
        raise InvalidParameterError(f"{name} must be finite [s]")
    if ta.size > 1 and np.any(np.diff(ta) < 0.0):
        raise InvalidParameterError(f"{name} must be non-decreasing [s]")
    return ta


def _data(x: Any, n: int, name: str = "x") -> np.ndarray:
    """``x`` as a float array whose axis 0 has length ``n`` (the samples)."""
    try:
        xa = np.asarray(x, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidParameterError(f"{name} must be a numeric array") from exc
    if xa.ndim == 0 or xa.shape[0] != n:
        raise InvalidParameterError(
            f"{name} must have the samples along axis 0 ({n} of them, one per time), "
            f"got shape {xa.shape}"
        )
    return xa


def _optional_time(name: str, value: Any) -> float | None:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InvalidParameterError(f"{name} = {value!r}: must be a real number [s] or None")
    v = float(value)
    if not math.isfinite(v):
        raise InvalidParameterError(f"{name} = {v}: must be finite [s]")
    return v


def _sample_rate(t: np.ndarray, name: str = "t") -> float:
    """Sampling frequency [Hz] of uniformly spaced ``t``; raises if the spacing varies.

    Uniform means every sample lies within 1e-6 of a step (plus rounding) of the straight
    line t[0] + k·dt, dt = (t[-1] − t[0]) / (n − 1).
    """
    n = t.size
    if n < 2:
        raise InvalidParameterError(f"{name} must have at least 2 samples, got {n}")
    dt = (t[-1] - t[0]) / (n - 1)
    if not dt > 0.0:
        raise InvalidParameterError(f"{name} must be increasing (spans {t[-1] - t[0]} s)")
    grid = t[0] + dt * np.arange(n)
    tol = 1e-6 * dt + 16.0 * np.finfo(float).eps * float(np.max(np.abs(t)))
    dev = float(np.max(np.abs(t - grid)))
    if dev > tol:
        raise InvalidParameterError(
            f"{name} must be uniformly sampled (a sample lies {dev:.3g} s off the grid of "
            f"step {dt:.6g} s, allowed {tol:.3g} s); resample first, e.g. with numpy.interp"
        )
    return 1.0 / dt


def _select(
    t: np.ndarray, t_start: Any, t_end: Any, names: tuple[str, str] = ("t_start", "t_end")
) -> np.ndarray:
    """Boolean mask of the samples of ``t`` in [t_start, t_end] (checked against the data)."""
    t0, t1 = float(t[0]), float(t[-1])
    a = _optional_time(names[0], t_start)
    b = _optional_time(names[1], t_end)
    a = t0 if a is None else a
    b = t1 if b is None else b
    step = (t1 - t0) / (t.size - 1) if t.size > 1 else 0.0
    tol = 1e-6 * step + 16.0 * np.finfo(float).eps * max(abs(t0), abs(t1), 1.0)
    for name, v in zip(names, (a, b), strict=True):
        if not (t0 - tol <= v <= t1 + tol):
            raise InvalidParameterError(
                f"{name} = {v} s lies outside the data, which span [{t0}, {t1}] s"
            )
    if a > b:
        raise InvalidParameterError(f"{names[0]} = {a} s must be <= {names[1]} = {b} s")
    mask = (t >= a - tol) & (t <= b + tol)
    if not np.any(mask):
        raise InvalidParameterError(
            f"the window [{names[0]}, {names[1]}] = [{a}, {b}] s holds no sample"
        )
    return mask


def window(t, x, t_start=None, t_end=None) -> tuple[np.ndarray, np.ndarray]:
    """The samples of ``x`` whose times lie in [t_start, t_end].

    Parameters
    ----------
    t : array_like (n,)
        Sample times [s], non-decreasing.
    x : array_like (n, ...)
        Samples, time along axis 0 (any unit).
    t_start : float, optional
        Start of the window [s], inclusive; default the first time. Must lie within the
        data.
    t_end : float, optional
        End of the window [s], inclusive; default the last time. Must lie within the data.

    Returns
    -------
    (numpy.ndarray (k,), numpy.ndarray (k, ...))
        The times [s] and samples (unit of ``x``) in the window.

    Raises
    ------
    maglev.InvalidParameterError
        ``t`` or ``x`` malformed, ``t_start`` or ``t_end`` outside the data, ``t_start`` after
        ``t_end``, or a window without samples.
    """
    ta = _time(t)
    xa = _data(x, ta.size)
    mask = _select(ta, t_start, t_end)
    return ta[mask], xa[mask]


def _windowed(x, t, t_start, t_end) -> np.ndarray:
    """``x`` as an array, restricted to [t_start, t_end] when ``t`` is given."""
    if t is None:
        if t_start is not None or t_end is not None:
            raise InvalidParameterError("t (sample times [s]) is needed to use t_start/t_end")
        try:
            xa = np.asarray(x, dtype=float)
        except (TypeError, ValueError) as exc:
            raise InvalidParameterError("x must be a numeric array") from exc
        if xa.ndim == 0 or xa.shape[0] == 0:
            raise InvalidParameterError(
                f"x must have at least one sample along axis 0, got shape {xa.shape}"
            )
        return xa
    return window(t, x, t_start, t_end)[1]


def std(x, t=None, t_start=None, t_end=None) -> np.ndarray | float:
    """Standard deviation along time (axis 0): √(mean((x − mean x)²)), population form.

    A sine of amplitude A over whole periods gives A/√2.

    Parameters
    ----------
    x : array_like (n, ...)
        Samples, time along axis 0 (any unit).
    t : array_like (n,), optional
        Sample times [s]; needed only with ``t_start``/``t_end``. Default: all samples.
    t_start, t_end : float, optional
        Time window [s], inclusive (see :func:`window`). Default: the whole record.

    Returns
    -------
    float or numpy.ndarray (...)
        Standard deviation per channel, in the unit of ``x``.
    """
    xa = _windowed(x, t, t_start, t_end)
    out = np.std(xa, axis=0)
    return float(out) if out.ndim == 0 else out


def peak_to_peak(x, t=None, t_start=None, t_end=None) -> np.ndarray | float:
    """Peak-to-peak value max(x) − min(x) along time (axis 0); 2A for a sine of amplitude A.

    Parameters
    ----------
    x : array_like (n, ...)
        Samples, time along axis 0 (any unit).
    t : array_like (n,), optional
        Sample times [s]; needed only with ``t_start``/``t_end``. Default: all samples.
    t_start, t_end : float, optional
        Time window [s], inclusive (see :func:`window`). Default: the whole record.

    Returns
    -------
    float or numpy.ndarray (...)
        Peak-to-peak value per channel, in the unit of ``x``.
    """
    xa = _windowed(x, t, t_start, t_end)
    out = np.ptp(xa, axis=0)
    return float(out) if out.ndim == 0 else out


def rms(x, t=None, t_start=None, t_end=None) -> np.ndarray | float:
    """Root mean square √(mean(x²)) along time (axis 0), mean included (unlike :func:`std`).

    A sine of amplitude A over whole periods gives A/√2; a constant c gives |c|.

    Parameters
    ----------
    x : array_like (n, ...)
        Samples, time along axis 0 (any unit).
    t : array_like (n,), optional
        Sample times [s]; needed only with ``t_start``/``t_end``. Default: all samples.
    t_start, t_end : float, optional
        Time window [s], inclusive (see :func:`window`). Default: the whole record.

    Returns
    -------
    float or numpy.ndarray (...)
        R.m.s. value per channel, in the unit of ``x``.
    """
    xa = _windowed(x, t, t_start, t_end)
    out = np.sqrt(np.mean(np.square(xa), axis=0))
    return float(out) if out.ndim == 0 else out


# ---- spectra --------------------------------------------------------------------------------


def psd(
    t, x, nperseg=None, window="hann", *, t_start=None, t_end=None
) -> tuple[np.ndarray, np.ndarray]:
    """One-sided power spectral density by Welch's method (``scipy.signal.welch``).

    Segments overlap by half, each has its mean removed (``detrend="constant"``) and is
    tapered by ``window``; the density is scaled so that its integral over frequency is the
    variance of the signal: a sine of amplitude A integrates to A²/2, white noise of variance
    σ² sampled at f_s has the level 2σ²/f_s.

    Parameters
    ----------
    t : array_like (n,)
        Sample times [s]; must be uniformly spaced.
    x : array_like (n, ...)
        Samples, time along axis 0 (any unit u).
    nperseg : int, optional
        Samples per segment (2 ≤ nperseg ≤ number of samples in the window). Default: the
        largest power of two not above a quarter of the samples (about seven half-overlapping
        segments), but at least 256 samples or the whole record if shorter. The frequency
        resolution is f_s / nperseg.
    window : str or tuple, default "hann"
        Taper of each segment, any window ``scipy.signal.get_window`` accepts.
    t_start, t_end : float, optional
        Time window [s] to analyse (see :func:`window`). Default: the whole record.

    Returns
    -------
    (numpy.ndarray (k,), numpy.ndarray (k, ...))
        Frequencies [Hz] from 0 to f_s/2 and the one-sided PSD [u²/Hz].

    Raises
    ------
    maglev.InvalidParameterError
        ``t`` not uniformly sampled, fewer than 2 samples, bad window bounds, bad ``nperseg``,
        ``x`` not finite in the window, or a PSD beyond the float range.
    """
    from scipy import signal  # here, not at the top: slow to import

    ta = _time(t)
    xa = _data(x, ta.size)
    mask = _select(ta, t_start, t_end)
    ta, xa = ta[mask], xa[mask]
    fs = _sample_rate(ta)
    n = ta.size
    if nperseg is None:
        seg = 1 << max(int(math.floor(math.log2(max(n // 4, 1)))), 0)
        seg = min(max(seg, 256), n)
    else:
        if isinstance(nperseg, bool) or not isinstance(nperseg, numbers.Integral):
            raise InvalidParameterError(f"nperseg = {nperseg!r}: must be an integer")
        seg = int(nperseg)
        if not 2 <= seg <= n:
            raise InvalidParameterError(
                f"nperseg = {seg}: must lie in [2, {n}] (the samples in the window)"
            )
    if not np.all(np.isfinite(xa)):
        k = int(np.flatnonzero(~np.isfinite(xa.reshape(n, -1)).any(axis=1))[0])
        raise InvalidParameterError(
            f"x: must be finite (sample {k} at t = {ta[k]} s is NaN or inf)"
        )
    # Where x² would overflow (or underflow), Welch on x / scale, then × scale²: a PSD that
    # fits the float range comes out finite.
    peak = float(np.max(np.abs(xa))) if xa.size else 0.0
    scale = peak if (peak > 1e150 or 0.0 < peak < 1e-150) else 1.0
    try:
        f, p = signal.welch(
            xa / scale,
            fs=fs,
            window=window,
            nperseg=seg,
            detrend="constant",
            axis=0,
            scaling="density",
            return_onesided=True,
        )
    except ValueError as exc:
        raise InvalidParameterError(f"window = {window!r}: {exc}") from exc
    with np.errstate(over="ignore"):
        p = p * scale * scale
    if not np.all(np.isfinite(p)):
        raise InvalidParameterError(
            f"x: its PSD overflows the float range (|x| up to {peak:.3g}); express x in a "
            "larger unit"
        )
    return f, p


# ---- ISO 2631-1 frequency weightings ---------------------------------------------------------

_INF = math.inf

ISO2631_PARAMETERS: dict[str, dict[str, Any]] = {
    "k": {
        "f1": 0.4, "f2": 100.0, "f3": 12.5, "f4": 12.5, "Q4": 0.63,
        "f5": 2.37, "Q5": 0.91, "f6": 3.35, "Q6": 0.91, "gain": 1.0,
        "source": "ISO 2631-1:1997 Annex A", "use": "z-axis, seat surface (vertical)",
    },
    "d": {
        "f1": 0.4, "f2": 100.0, "f3": 2.0, "f4": 2.0, "Q4": 0.63,
        "f5": _INF, "Q5": _INF, "f6": _INF, "Q6": _INF, "gain": 1.0,
        "source": "ISO 2631-1:1997 Annex A", "use": "x- and y-axis, seat surface (horizontal)",
    },
    "f": {
        "f1": 0.08, "f2": 0.63, "f3": _INF, "f4": 0.25, "Q4": 0.86,
        "f5": 0.0625, "Q5": 0.80, "f6": 0.1, "Q6": 0.80, "gain": 1.0,
        "source": "ISO 2631-1:1997 Annex A", "use": "motion sickness (vertical)",
    },
    "c": {
        "f1": 0.4, "f2": 100.0, "f3": 8.0, "f4": 8.0, "Q4": 0.63,
        "f5": _INF, "Q5": _INF, "f6": _INF, "Q6": _INF, "gain": 1.0,
        "source": "ISO 2631-1:1997 Annex A", "use": "x-axis, seat back",
    },
    "e": {
        "f1": 0.4, "f2": 100.0, "f3": 1.0, "f4": 1.0, "Q4": 0.63,
        "f5": _INF, "Q5": _INF, "f6": _INF, "Q6": _INF, "gain": 1.0,
        "source": "ISO 2631-1:1997 Annex A", "use": "rotational vibration, seat",
    },
    "j": {
        "f1": 0.4, "f2": 100.0, "f3": _INF, "f4": _INF, "Q4": _INF,
        "f5": 3.75, "Q5": 0.91, "f6": 5.32, "Q6": 0.91, "gain": 1.0,
        "source": "ISO 2631-1:1997 Annex A", "use": "vertical, under the head (recumbent)",
    },
    "b": {
        "f1": 0.4, "f2": 100.0, "f3": 16.0, "f4": 16.0, "Q4": 0.55,
        "f5": 2.5, "Q5": 0.90, "f6": 4.0, "Q6": 0.95, "gain": 1.024,
        "source": "BS 6841:1987 (step gain 0.4 at low frequency)",
        "use": "vertical, seat surface (BS 6841; used for rail vehicles)",
    },
}  # fmt: skip
"""Parameters of the frequency weightings, by kind (``"k"`` for Wk …).

Frequencies f1…f6 [Hz] and quality factors Q4…Q6 (dimensionless) as in the parameter table
of ISO 2631-1:1997 Annex A; ``inf`` marks a factor the table leaves out (it is then 1).
``gain`` multiplies the upward step H_s: 1 for every ISO 2631-1 weighting. Wb is not in
ISO 2631-1; its values are those of BS 6841:1987, whose step has the low-frequency gain
0.4 = 1.024 (f5/f6)² (check against the edition you work to: ISO 2631-4 and EN 12299 quote
Wb with slightly different quality factors). The band limitation is a Butterworth pair
(Q1 = Q2 = 1/√2)."""


def _kind(kind: Any) -> str:
    k = str(kind).strip().lower()
    if k.startswith("w") and len(k) == 2:
        k = k[1]
    if k not in ISO2631_PARAMETERS:
        allowed = ", ".join(repr(x) for x in ISO2631_PARAMETERS)
        raise InvalidParameterError(
            f"kind = {kind!r}: unknown frequency weighting; allowed {allowed} (or 'Wk' …)"
        )
    return k


def _quadratic_roots(w: float, q: float) -> np.ndarray:
    """Roots of s² + (w/q) s + w² (a complex pair for q > 1/2)."""
    return np.roots([1.0, w / q, w * w]).astype(complex)


def _sections(kind: str) -> list[tuple[np.ndarray, np.ndarray, float, float]]:
    """The analogue factors of a weighting as (zeros, poles, gain, prewarp frequency [Hz]).

    Zeros and poles in rad/s. In order: high pass, low pass, a–v transition, upward step.
    """
    p = ISO2631_PARAMETERS[kind]
    w = {key: 2.0 * math.pi * p[key] for key in ("f1", "f2", "f3", "f4", "f5", "f6")}
    empty = np.zeros(0, dtype=complex)
    out = []
    # band limiting: H_h = s² / (s² + √2 ω1 s + ω1²), H_l = ω2² / (s² + √2 ω2 s + ω2²)
    butterworth = 1.0 / math.sqrt(2.0)
    out.append((np.zeros(2, dtype=complex), _quadratic_roots(w["f1"], butterworth), 1.0, p["f1"]))
    out.append((empty, _quadratic_roots(w["f2"], butterworth), w["f2"] ** 2, p["f2"]))
    # a–v transition: H_t = (ω4²/ω3) (s + ω3) / (s² + ω4/Q4 s + ω4²)
    if math.isfinite(p["f4"]):
        poles = _quadratic_roots(w["f4"], p["Q4"])
        if math.isfinite(p["f3"]):
            zeros, gain = np.array([-w["f3"]], dtype=complex), w["f4"] ** 2 / w["f3"]
        else:
            zeros, gain = empty, w["f4"] ** 2
        out.append((zeros, poles, gain, p["f4"]))
    # upward step: H_s = gain (s² + ω5/Q5 s + ω5²) / (s² + ω6/Q6 s + ω6²)
    if math.isfinite(p["f5"]):
        zeros, poles = _quadratic_roots(w["f5"], p["Q5"]), _quadratic_roots(w["f6"], p["Q6"])
        out.append((zeros, poles, float(p["gain"]), math.sqrt(p["f5"] * p["f6"])))
    return out


def iso2631_weighting(kind: str = "k") -> tuple[np.ndarray, np.ndarray]:
    """Analogue transfer function of an ISO 2631-1 frequency weighting, H(s) = b(s) / a(s).

    Built from the Annex A definition (see the module docstring) with the parameters of
    :data:`ISO2631_PARAMETERS`: band limitation × a–v transition × upward step.

    Parameters
    ----------
    kind : str, default "k"
        ``"k"`` (Wk, vertical), ``"d"`` (Wd, horizontal), ``"f"`` (Wf, motion sickness),
        ``"c"``, ``"e"``, ``"j"`` (ISO 2631-1 additional weightings) or ``"b"`` (Wb of
        BS 6841); ``"Wk"`` etc. are accepted too.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        Numerator and denominator coefficients in descending powers of s [rad/s], as
        ``scipy.signal.freqs`` takes them; the weighting itself is dimensionless.
    """
    from scipy import signal  # here, not at the top: slow to import

    secs = _sections(_kind(kind))
    z = np.concatenate([s[0] for s in secs])
    p = np.concatenate([s[1] for s in secs])
    k = float(np.prod([s[2] for s in secs]))
    b, a = signal.zpk2tf(z, p, k)
    return np.real(b), np.real(a)


def _response(kind: str, f: np.ndarray) -> np.ndarray:
    """Complex analogue response H(j 2π f) of a weighting, evaluated factor by factor."""
    s = 2j * math.pi * f
    h = np.ones_like(s)
    for zeros, poles, gain, _ in _sections(kind):
        num = np.full_like(s, gain)
        for z in zeros:
            num = num * (s - z)
        den = np.ones_like(s)
        for p in poles:
            den = den * (s - p)
        h = h * num / den
    return h


def iso2631_weight_magnitude(kind: str, f) -> np.ndarray | float:
    """Magnitude |H(j 2π f)| of an ISO 2631-1 frequency weighting (dimensionless).

    The weighting factors of ISO 2631-1 Table 3 (×1000 there) are these magnitudes at the
    one-third-octave centre frequencies.

    Parameters
    ----------
    kind : str
        Weighting, as for :func:`iso2631_weighting` (``"k"``, ``"d"``, …).
    f : float or array_like
        Frequencies [Hz], finite and ≥ 0.

    Returns
    -------
    float or numpy.ndarray
        |H| at each frequency, same shape as ``f`` (0 at f = 0).
    """
    k = _kind(kind)
    fa = np.asarray(f, dtype=float)
    if not np.all(np.isfinite(fa)) or np.any(fa < 0.0):
        raise InvalidParameterError("f must be finite and >= 0 [Hz]")
    mag = np.abs(_response(k, fa))
    return float(mag) if mag.ndim == 0 else mag


def _digital_sos(kind: str, fs: float) -> np.ndarray:
    """Second-order sections of the weighting sampled at ``fs`` [Hz] (bilinear, prewarped).

    Each analogue factor is mapped on its own with the bilinear transform, prewarped so
    that it is exact at its characteristic frequency (f1, f2, f4, √(f5 f6)), or at fs/4 if
    that frequency lies above fs/4.
    """
    from scipy import signal  # here, not at the top: slow to import

    rows = []
    for zeros, poles, gain, f_warp in _sections(kind):
        fw = min(f_warp, 0.25 * fs)
        fs_warped = math.pi * fw / math.tan(math.pi * fw / fs)
        zd, pd, kd = signal.bilinear_zpk(zeros, poles, gain, fs_warped)
        rows.append(signal.zpk2sos(zd, pd, kd))
    return np.vstack(rows)


_FILTER_RATE = 1000.0
"""Least sampling rate [Hz] at which :func:`iso2631_filter` runs its digital filter; slower
records are upsampled by an integer factor first (``scipy.signal.resample_poly``)."""


def _method(method: Any) -> str:
    if method not in ("filter", "fft"):
        raise InvalidParameterError(f"method = {method!r}: must be 'filter' or 'fft'")
    return method


def iso2631_filter(t, a, kind: str = "k", *, method: str = "filter") -> np.ndarray:
    """The frequency-weighted time history a_w(t) of an acceleration (ISO 2631-1 Annex A).

    Parameters
    ----------
    t : array_like (n,)
        Sample times [s]; must be uniformly spaced.
    a : array_like (n, ...)
        Acceleration [m/s²] (or any unit; the weighting is dimensionless), time along axis 0.
    kind : str, default "k"
        Weighting, as for :func:`iso2631_weighting`.
    method : {"filter", "fft"}, default "filter"
        ``"filter"``: a causal digital filter, as a vibration meter applies it: each analogue
        factor is discretised by the bilinear transform prewarped at its own characteristic
        frequency (f1, f2, f4 and √(f5 f6); capped at f_s/4) and the second-order sections
        run with ``scipy.signal.sosfilt`` from the steady state of the first sample (so a
        constant offset, which the weighting removes, starts no transient). Records sampled
        below 1 kHz are first upsampled by an integer factor to at least 1 kHz
        (``scipy.signal.resample_poly``) and the output taken back at the original times, so
        that the bilinear frequency warping stays small: the magnitude is within 0.5 % of
        the analogue one up to 40 Hz (or 0.8 × the Nyquist frequency, if lower). The
        weighting's own start-up transient lasts a few seconds (high pass at f1 = 0.4 Hz):
        evaluate after it. ``"fft"``: the exact analogue response H(j 2π f) applied to the
        discrete Fourier transform of the record (circular: the record is treated as one
        period of a periodic signal).

    Returns
    -------
    numpy.ndarray (n, ...)
        Weighted signal, in the unit of ``a``.
    """
    from scipy import signal  # here, not at the top: slow to import

    k = _kind(kind)
    _method(method)
    ta = _time(t)
    aa = _data(a, ta.size, "a")
    fs = _sample_rate(ta)
    if method == "filter":
        up = max(1, math.ceil(_FILTER_RATE / fs - 1e-9))
        x = aa if up == 1 else signal.resample_poly(aa, up, 1, axis=0, padtype="line")
        sos = _digital_sos(k, fs * up)
        zi = signal.sosfilt_zi(sos)
        zi = zi.reshape(zi.shape + (1,) * (aa.ndim - 1)) * aa[0][np.newaxis, np.newaxis]
        out, _ = signal.sosfilt(sos, x, axis=0, zi=zi)
        return out[::up] if up > 1 else out
    n = ta.size
    spec = np.fft.rfft(aa, axis=0)
    h = _response(k, np.fft.rfftfreq(n, d=1.0 / fs))
    spec = spec * h.reshape(h.shape + (1,) * (aa.ndim - 1))
    return np.fft.irfft(spec, n=n, axis=0)


def weighted_rms(
    t, a, kind: str = "k", *, t_start=None, t_end=None, method: str = "filter"
) -> np.ndarray | float:
    """Frequency-weighted r.m.s. acceleration a_w (ISO 2631-1 clause 6.1, Annex A weighting).

    a_w = √(mean(a_w(t)²)) over [t_start, t_end]. A sine of amplitude A at frequency f gives
    |W(f)| A/√2.

    Parameters
    ----------
    t : array_like (n,)
        Sample times [s]; must be uniformly spaced.
    a : array_like (n, ...)
        Acceleration [m/s²], time along axis 0.
    kind : str, default "k"
        Weighting, as for :func:`iso2631_weighting` (``"k"`` vertical, ``"d"`` horizontal).
    t_start, t_end : float, optional
        Averaging window [s] (see :func:`window`). Default: the whole record.
    method : {"filter", "fft"}, default "filter"
        ``"filter"``: the whole record is weighted by the causal digital filter of
        :func:`iso2631_filter`, then averaged over the window (start the window a few
        seconds after the record, or after any transient, so that the filter has settled).
        ``"fft"``: only the window is used; its discrete Fourier transform is weighted by
        |H(j 2π f)|² and summed (Parseval). Exact for a record of whole periods; for a
        stationary random signal the two agree.

    Returns
    -------
    float or numpy.ndarray (...)
        a_w per channel [m/s²] (the unit of ``a``).
    """
    k = _kind(kind)
    _method(method)
    ta = _time(t)
    aa = _data(a, ta.size, "a")
    mask = _select(ta, t_start, t_end)
    if method == "filter":
        aw = iso2631_filter(ta, aa, k, method="filter")[mask]
        out = np.sqrt(np.mean(np.square(aw), axis=0))
    else:
        tw, aw = ta[mask], aa[mask]
        fs = _sample_rate(tw)
        n = tw.size
        spec = np.fft.rfft(aw, axis=0)
        h2 = np.abs(_response(k, np.fft.rfftfreq(n, d=1.0 / fs))) ** 2
        lines = np.full(h2.shape, 2.0)  # one-sided: each line stands for ±f
        lines[0] = 1.0
        if n % 2 == 0:
            lines[-1] = 1.0
        wgt = (lines * h2).reshape(h2.shape + (1,) * (aw.ndim - 1))
        out = np.sqrt(np.sum(wgt * np.abs(spec) ** 2, axis=0)) / n
    return float(out) if np.ndim(out) == 0 else out


# ---- vibration total value and comfort -------------------------------------------------------

_FACTORS = {"comfort": (1.0, 1.0, 1.0), "health": (1.4, 1.4, 1.0)}

COMFORT_REACTIONS: tuple[tuple[float, float, str], ...] = (
    (0.0, 0.315, "not uncomfortable"),
    (0.315, 0.63, "a little uncomfortable"),
    (0.5, 1.0, "fairly uncomfortable"),
    (0.8, 1.6, "uncomfortable"),
    (1.25, 2.5, "very uncomfortable"),
    (2.0, _INF, "extremely uncomfortable"),
)
"""Likely reactions to the vibration total value a_v in public transport, ISO 2631-1:1997
Annex C (C.2.3): (lower [m/s²], upper [m/s²], reaction). The bands overlap on purpose; the
first is "less than 0.315", the last "greater than 2"."""


def comfort_reaction(a_v: float) -> tuple[str, ...]:
    """The comfort reactions of ISO 2631-1 Annex C (C.2.3) whose band holds ``a_v``.

    Parameters
    ----------
    a_v : float
        Vibration total value (or a single weighted r.m.s. acceleration) [m/s²], ≥ 0.

    Returns
    -------
    tuple of str
        One or two reactions, as the bands overlap: e.g. 0.2 → ("not uncomfortable",),
        0.55 → ("a little uncomfortable", "fairly uncomfortable"). Bounds are inclusive
        except "less than 0.315" and "greater than 2".
    """
    if isinstance(a_v, bool) or not isinstance(a_v, numbers.Real) or not a_v >= 0.0:
        raise InvalidParameterError(f"a_v = {a_v!r}: must be a real number >= 0 [m/s²]")
    v = float(a_v)
    out = []
    for lo, hi, label in COMFORT_REACTIONS:
        if lo == 0.0:
            inside = v < hi
        elif math.isinf(hi):
            inside = v > lo
        else:
            inside = lo <= v <= hi
        if inside:
            out.append(label)
    return tuple(out)


def _factors(factors: Any) -> tuple[float, float, float]:
    if isinstance(factors, str):
        if factors not in _FACTORS:
            raise InvalidParameterError(
                f"factors = {factors!r}: must be 'comfort', 'health' or (k_x, k_y, k_z)"
            )
        return _FACTORS[factors]
    try:
        kx, ky, kz = (float(v) for v in factors)
    except (TypeError, ValueError) as exc:
        raise InvalidParameterError(
            f"factors = {factors!r}: must be 'comfort', 'health' or (k_x, k_y, k_z)"
        ) from exc
    if not all(math.isfinite(v) and v >= 0.0 for v in (kx, ky, kz)):
        raise InvalidParameterError(f"factors = {factors!r}: must be finite and >= 0")
    return kx, ky, kz


def vibration_total_value(a_wx, a_wy, a_wz, factors="comfort") -> float:
    """Vibration total value a_v = √(k_x² a_wx² + k_y² a_wy² + k_z² a_wz²), ISO 2631-1 §6.5.

    Parameters
    ----------
    a_wx, a_wy, a_wz : float
        Weighted r.m.s. accelerations along x, y, z [m/s²] (Wd, Wd, Wk on a seat surface).
    factors : {"comfort", "health"} or (float, float, float), default "comfort"
        Multiplying factors (k_x, k_y, k_z), dimensionless. ``"comfort"`` = (1, 1, 1), the
        factors of clause 8.2 for the translational vibration of the supporting seat surface
        of a seated person (and for a standing person); ``"health"`` = (1.4, 1.4, 1), those
        of clause 7.2 for the health assessment of a seated person.

    Returns
    -------
    float
        a_v [m/s²].
    """
    kx, ky, kz = _factors(factors)
    vals = []
    for name, v in (("a_wx", a_wx), ("a_wy", a_wy), ("a_wz", a_wz)):
        fv = float(v) if isinstance(v, numbers.Real) and not isinstance(v, bool) else math.nan
        if not (math.isfinite(fv) and fv >= 0.0):
            raise InvalidParameterError(f"{name} = {v!r}: must be finite and >= 0 [m/s²]")
        vals.append(fv)
    return math.sqrt((kx * vals[0]) ** 2 + (ky * vals[1]) ** 2 + (kz * vals[2]) ** 2)


def ride_comfort(
    result: Result,
    body: str | None = None,
    t_start=None,
    t_end=None,
    *,
    factors="comfort",
    vertical: str = "k",
    method: str = "filter",
) -> dict[str, Any]:
    """ISO 2631-1:1997 ride comfort of a body's acceleration: a_w per axis, a_v, the reaction.

    The acceleration used is the body origin's acceleration in the world frame (x along the
    track, y to the left, z up), standing in for the floor or seat a passenger or load
    sits on; the weighting removes its constant part. Weighted r.m.s. values (clause 6.1)
    use Wd for x and y and Wk for z (clause 8.2, seat surface); they combine into the
    vibration total value a_v (clause 6.5) with the factors ``factors``, and a_v is placed in
    the comfort bands of Annex C (C.2.3), meant for public transport.

    Parameters
    ----------
    result : maglev.result.Result
        The run (uniformly sampled output times).
    body : str, optional
        Body name in ``result.bodies``. Default: the main body (``result.body_names[0]``).
    t_start, t_end : float, optional
        Averaging window [s] (see :func:`window`). Default: the whole run; for a running
        study start it after the start transient (and a few seconds after the record
        begins, for the weighting filter to settle).
    factors : {"comfort", "health"} or (float, float, float), default "comfort"
        Axis factors (k_x, k_y, k_z), see :func:`vibration_total_value`. The default
        (1, 1, 1) is ISO 2631-1's choice for comfort on a seat surface; (1.4, 1.4, 1)
        (``"health"``) is its choice for health.
    vertical : str, default "k"
        Weighting of the z axis: ``"k"`` (Wk, ISO 2631-1) or ``"b"`` (Wb of BS 6841).
    method : {"filter", "fft"}, default "filter"
        How the weighting is applied, see :func:`weighted_rms`.

    Returns
    -------
    dict
        ``a_wx``, ``a_wy``, ``a_wz`` [m/s²]; ``a_v`` [m/s²]; ``comfort`` (str, the reactions
        of :func:`comfort_reaction` joined by " / "); ``comfort_reactions`` (tuple of str);
        ``weightings`` (("Wd", "Wd", "Wk")); ``factors`` ((k_x, k_y, k_z)); ``body``;
        ``window`` ((t_start, t_end) [s] actually used); ``method``; ``standard``.
    """
    if body is None:
        body = result.body_names[0]
    if body not in result.bodies:
        raise InvalidParameterError(
            f"body = {body!r}: not a body of this result; bodies are {list(result.bodies)}"
        )
    vk = _kind(vertical)
    k = _factors(factors)
    t = _time(result.t, "result.t")
    acc = result.bodies[body]["acceleration"]
    mask = _select(t, t_start, t_end)
    a_w = weighted_rms(t, acc[:, :2], "d", t_start=t_start, t_end=t_end, method=method)
    a_wz = weighted_rms(t, acc[:, 2], vk, t_start=t_start, t_end=t_end, method=method)
    a_wx, a_wy = float(a_w[0]), float(a_w[1])
    a_v = vibration_total_value(a_wx, a_wy, a_wz, k)
    reactions = comfort_reaction(a_v)
    tw = t[mask]
    return {
        "a_wx": a_wx,
        "a_wy": a_wy,
        "a_wz": float(a_wz),
        "a_v": a_v,
        "comfort": " / ".join(reactions),
        "comfort_reactions": reactions,
        "weightings": ("Wd", "Wd", f"W{vk}"),
        "factors": k,
        "body": body,
        "window": (float(tw[0]), float(tw[-1])),
        "method": method,
        "standard": "ISO 2631-1:1997 (weightings Annex A, a_v clause 6.5, comfort Annex C)",
    }


# ---- Sperling ride index ---------------------------------------------------------------------


def _sperling_factor(f: np.ndarray, direction: str) -> np.ndarray:
    """Sperling's frequency factor F(f) (dimensionless) for f [Hz]."""
    if direction == "vertical":
        return np.where(f < 5.9, 0.325 * f**2, np.where(f < 20.0, 400.0 / f**2, 1.0))
    return np.where(f < 5.4, 0.8 * f**2, np.where(f < 26.0, 650.0 / f**2, 1.0))


def sperling_index(
    t, a, direction: str = "vertical", *, t_start=None, t_end=None, f_min=0.5, f_max=30.0
) -> np.ndarray | float:
    """Sperling's ride index W_z of an acceleration record (rail-vehicle practice).

    For one harmonic of peak amplitude b [cm/s²] at frequency f [Hz],
    W_z = 0.896 (b³/f · F(f))^(1/10); harmonics combine as W_z = (Σ W_z,i¹⁰)^(1/10), so

        W_z = 0.896 · (Σ_i b_i³ F(f_i) / f_i)^(1/10)

    over the lines of the discrete Fourier transform of the (mean-free) record in
    [f_min, f_max]. Frequency factor: vertical F = 0.325 f² (f < 5.9 Hz), 400/f²
    (5.9–20 Hz), 1 (above); horizontal F = 0.8 f² (f < 5.4 Hz), 650/f² (5.4–26 Hz), 1
    (above). Scale: 1 very good, 2 good, 3 satisfactory, 4 acceptable for running, 4.5 not
    acceptable, 5 dangerous.

    The line sum is exact for a record holding whole periods of its harmonics. For random
    vibration it depends somewhat on the frequency resolution (b³ does not add like power:
    one line split into two of the same power lowers W_z by 2^(−1/20), 3.4 %), so compare
    records of the same length.

    Parameters
    ----------
    t : array_like (n,)
        Sample times [s]; must be uniformly spaced.
    a : array_like (n, ...)
        Acceleration [m/s²] (converted to cm/s² inside), time along axis 0.
    direction : {"vertical", "horizontal"}, default "vertical"
        Which frequency factor to use ("lateral" is accepted for horizontal).
    t_start, t_end : float, optional
        Time window [s] (see :func:`window`). Default: the whole record.
    f_min, f_max : float, default 0.5, 30.0
        Frequency band of the sum [Hz], 0 < f_min < f_max.

    Returns
    -------
    float or numpy.ndarray (...)
        W_z per channel (dimensionless).
    """
    d = {"vertical": "vertical", "horizontal": "horizontal", "lateral": "horizontal"}.get(
        str(direction).lower()
    )
    if d is None:
        raise InvalidParameterError(
            f"direction = {direction!r}: must be 'vertical' or 'horizontal'"
        )
    for name, v in (("f_min", f_min), ("f_max", f_max)):
        if isinstance(v, bool) or not isinstance(v, numbers.Real) or not 0.0 < v < _INF:
            raise InvalidParameterError(f"{name} = {v!r}: must be finite and > 0 [Hz]")
    if not f_min < f_max:
        raise InvalidParameterError(f"f_min = {f_min} Hz must be < f_max = {f_max} Hz")
    tw, aw = window(t, _data(a, np.size(t), "a"), t_start, t_end)
    fs = _sample_rate(tw)
    n = tw.size
    b = np.abs(np.fft.rfft(aw - np.mean(aw, axis=0), axis=0)) * (2.0 / n) * 100.0  # cm/s²
    if n % 2 == 0:
        b[-1] *= 0.5  # the Nyquist line has no mirror
    f = np.fft.rfftfreq(n, d=1.0 / fs)
    sel = (f >= f_min) & (f <= f_max)
    fsel = f[sel]
    terms = b[sel] ** 3 * (_sperling_factor(fsel, d) / fsel).reshape(
        fsel.shape + (1,) * (aw.ndim - 1)
    )
    out = 0.896 * np.sum(terms, axis=0) ** 0.1
    return float(out) if np.ndim(out) == 0 else out


# ---- figures --------------------------------------------------------------------------------

_LEGEND = {"loc": "upper left", "bbox_to_anchor": (1.01, 1.0), "fontsize": "small"}

_MAGNET_PLOTS = {
    # channel: (scale to the plotted unit, axis label)
    "gap": (1e3, "air gap [mm]"),
    "gap_rate": (1e3, "gap rate [mm/s]"),
    "current": (1.0, "coil current [A]"),
    "current_ref": (1.0, "current command [A]"),
    "force": (1.0, "magnet force [N]"),
}
_BODY_PLOTS = {
    "acceleration": (1.0, "acceleration [m/s²]"),
    "velocity": (1.0, "velocity [m/s]"),
    "position": (1e3, "position [mm]"),
}


def _runs(results: Any) -> list[tuple[str | None, Result]]:
    """(label, result) pairs from a Result, a sequence of Results or a mapping label→Result."""
    if hasattr(results, "t") and hasattr(results, "bodies"):
        return [(None, results)]
    if isinstance(results, Mapping):
        runs = [(str(k), v) for k, v in results.items()]
    elif isinstance(results, Sequence) and not isinstance(results, str):
        runs = [(str(r.meta.get("label", f"run {k}")), r) for k, r in enumerate(results)]
    else:
        raise InvalidParameterError(
            "result must be a Result, a sequence of Results or a mapping label → Result"
        )
    if not runs or not all(hasattr(r, "t") and hasattr(r, "bodies") for _, r in runs):
        raise InvalidParameterError("result holds no Result to plot")
    return runs


def _sensor_columns(result: Result, sensors: Any, several: bool) -> list[int]:
    names = list(result.magnet_names)
    if sensors is None:
        return [0] if several and names else list(range(len(names)))
    if isinstance(sensors, str | numbers.Integral):
        sensors = [sensors]
    cols = []
    for s in sensors:
        if isinstance(s, str):
            if s not in names:
                raise InvalidParameterError(f"sensors: {s!r} is not a magnet; magnets {names}")
            cols.append(names.index(s))
        elif isinstance(s, numbers.Integral) and not isinstance(s, bool) and 0 <= s < len(names):
            cols.append(int(s))
        else:
            raise InvalidParameterError(
                f"sensors: {s!r} must be a magnet name or a column index in [0, {len(names)})"
            )
    return cols


def plot_histories(
    result,
    channels: Sequence[str] = ("gap", "acceleration"),
    sensors=None,
    path: str | os.PathLike[str] | None = None,
    *,
    body: str | None = None,
    axis: str = "z",
    t_start=None,
    t_end=None,
    title: str | None = None,
    dpi: float = 150.0,
) -> Figure:
    """Stacked time histories, one panel per channel, like seed 002 Figs 12–14.

    One run: each magnet channel shows one line per sensor (Fig. 12: gaps and forces of the
    four corners). Several runs (a sequence, or a mapping label → run): the lines of every
    run are overlaid, by default only the first sensor (Figs 13–14: gap at sensor 1 and car
    body acceleration for several springs).

    Parameters
    ----------
    result : Result, sequence of Result or mapping str → Result
        The run(s). Labels of a sequence come from ``meta["label"]`` if set, else
        ``run 0``, ``run 1`` …
    channels : sequence of str, default ("gap", "acceleration")
        Panels, top to bottom. Magnet channels: ``"gap"`` [mm], ``"gap_rate"`` [mm/s],
        ``"current"`` [A], ``"current_ref"`` [A], ``"force"`` [N]; body channels (of
        ``body``, world frame, components ``axis``): ``"acceleration"`` [m/s²],
        ``"velocity"`` [m/s], ``"position"`` [mm].
    sensors : int, str or sequence of them, optional
        Magnets to draw: column indices (0-based, so seed 002's sensor 1 is 0) or magnet
        names. Default: all magnets for one run, the first for several.
    path : str or path-like, optional
        Save the figure there (format from the suffix, e.g. ``.png``); the folder must exist.
        Default: not saved.
    body : str, optional
        Body of the body channels. Default: each run's main body.
    axis : str, default "z"
        Components of the body channels, any of ``"x"``, ``"y"``, ``"z"`` (e.g. ``"xyz"``).
    t_start, t_end : float, optional
        Time span to draw [s] (see :func:`window`). Default: the whole run.
    title : str, optional
        Figure title. Default: ``meta["title"]`` of a single run, else a generic title.
    dpi : float, default 150.0
        Resolution when saving [dots per inch].

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    runs = _runs(result)
    several = len(runs) > 1
    if isinstance(channels, str):
        channels = (channels,)
    channels = tuple(channels)
    if not channels:
        raise InvalidParameterError("channels must name at least one channel")
    for ch in channels:
        if ch not in _MAGNET_PLOTS and ch not in _BODY_PLOTS:
            allowed = ", ".join([*_MAGNET_PLOTS, *_BODY_PLOTS])
            raise InvalidParameterError(f"channels: {ch!r} unknown; allowed {allowed}")
    axes_sel = str(axis).lower()
    if not axes_sel or any(c not in "xyz" for c in axes_sel):
        raise InvalidParameterError(f"axis = {axis!r}: must be made of 'x', 'y', 'z'")

    fig = Figure(figsize=(9.0, 2.2 + 2.0 * len(channels)), layout="constrained")
    axs = np.atleast_1d(fig.subplots(len(channels), 1, sharex=True, squeeze=False)[:, 0])
    t_lo, t_hi = math.inf, -math.inf
    for r_index, (label, run) in enumerate(runs):
        t = _time(run.t, "result.t")
        mask = _select(t, t_start, t_end)
        tw = t[mask]
        t_lo, t_hi = min(t_lo, float(tw[0])), max(t_hi, float(tw[-1]))
        cols = _sensor_columns(run, sensors, several)
        for ax, ch in zip(axs, channels, strict=True):
            if ch in _MAGNET_PLOTS:
                scale, _ = _MAGNET_PLOTS[ch]
                data = getattr(run, ch)
                for c_index, j in enumerate(cols):
                    color = f"C{(r_index if several else c_index) % 10}"
                    style = "-" if not several else ("-", "--", ":", "-.")[c_index % 4]
                    name = run.magnet_names[j]
                    text = name if label is None else f"{label}: {name}"
                    ax.plot(tw, data[mask, j] * scale, color=color, ls=style, lw=1.0, label=text)
            else:
                scale, _ = _BODY_PLOTS[ch]
                bname = run.body_names[0] if body is None else body
                if bname not in run.bodies:
                    raise InvalidParameterError(
                        f"body = {bname!r}: not a body of this result; bodies are "
                        f"{list(run.bodies)}"
                    )
                data = run.bodies[bname][ch]
                for c_index, comp in enumerate(axes_sel):
                    color = f"C{(r_index if several else c_index) % 10}"
                    style = "-" if not several else ("-", "--", ":")[c_index % 3]
                    text = f"{bname} {comp}" if label is None else f"{label}: {bname} {comp}"
                    k = "xyz".index(comp)
                    ax.plot(tw, data[mask, k] * scale, color=color, ls=style, lw=1.0, label=text)
    for ax, ch in zip(axs, channels, strict=True):
        ax.set_ylabel((_MAGNET_PLOTS.get(ch) or _BODY_PLOTS[ch])[1])
        ax.grid(True, alpha=0.3)
        ax.legend(**_LEGEND)
    axs[-1].set_xlabel("time [s]")
    if t_hi > t_lo:
        axs[-1].set_xlim(t_lo, t_hi)
    if title is None:
        title = runs[0][1].meta.get("title") if not several else None
    fig.suptitle(title or "Time histories")
    if path is not None:
        fig.savefig(os.fspath(path), dpi=dpi)
    return fig
