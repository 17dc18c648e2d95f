"""Running a compiled model: integration settings in, a :class:`maglev.Result` out."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from maglev._maglev import InvalidParameterError, Model
from maglev._validate import count, positive
from maglev.diagnosis import issue_warnings
from maglev.result import Result

#: Default of ``max_steps``: bounds the cost of a run (RK4 refuses a finer grid up front,
#: DOPRI5 stops with a ``step_limit`` status).
DEFAULT_MAX_STEPS = 10_000_000


def rk4_step(
    model: Model,
    *,
    t_end: float,
    y0: np.ndarray | None = None,
    base: float = 1e-3,
    margin: float | None = None,
) -> float:
    """The largest RK4 step ``base / 2**k`` (k = 0, 1, …, at most 20) within ``margin`` of
    RK4's stability bound for the model's fastest linear mode at ``y0`` (see
    :func:`simulate`'s ``check_step``).

    Parameters
    ----------
    model : maglev.Model
        The model to run.
    t_end : float
        End time of the run [s] (the controllers' phases up to it are examined).
    y0 : array or None
        Start state; default the model's own.
    base : float, default 1e-3
        The step to start from [s]; the result divides it by a power of two, so an output
        interval that is a multiple of ``base`` stays a multiple of the step.
    margin : float or None
        Fraction of the stability bound to stay within; default
        :data:`maglev.warnings.STEP_MARGIN` (no :class:`~maglev.warnings.StepSizeWarning`).

    Returns
    -------
    float
        The step [s]; ``base`` if no mode limits it.
    """
    from maglev.warnings import STEP_MARGIN

    base = positive("base", base, "s")
    margin = STEP_MARGIN if margin is None else positive("margin", margin, "")
    y = model.initial_state() if y0 is None else np.ascontiguousarray(y0, dtype=float)
    bound = model.rk4_step_bound(y, positive("t_end", t_end, "s"))
    dt = base
    if bound is not None:
        for _ in range(20):
            if dt <= margin * bound[0]:
                break
            dt *= 0.5
    return dt


def simulate(
    model: Model,
    *,
    t_end: float,
    dt: float = 1e-3,
    output_rate: float | None = None,
    method: str = "rk4",
    rtol: float = 1e-6,
    atol: float = 1e-9,
    max_step: float = 0.01,
    max_steps: int = DEFAULT_MAX_STEPS,
    check_step: bool = True,
    y0: np.ndarray | None = None,
    meta: Mapping[str, Any] | None = None,
) -> Result:
    """Runs ``model`` over [0, ``t_end``] and returns its :class:`Result`.

    Parameters
    ----------
    model : maglev.Model
        A compiled model (:meth:`maglev.ModelBuilder.build`).
    t_end : float
        End time [s] (> 0).
    dt : float, default 1e-3
        RK4 step [s], or the first step tried by ``"dopri5"``.
    output_rate : float or None, default None
        Output samples per second [Hz]. For RK4, 1/output_rate must be a multiple of
        ``dt``. Default: 1 kHz, or every step if the step is longer than 1 ms.
    method : {"rk4", "dopri5"}, default "rk4"
        Fixed-step classical Runge–Kutta, or adaptive Dormand–Prince 5(4) with dense output.
    rtol, atol : float, default 1e-6, 1e-9
        Tolerances of ``"dopri5"`` (atol in the units of each state entry).
    max_step : float, default 0.01
        Largest ``"dopri5"`` step [s].
    max_steps : int, default 10_000_000
        Most integrator steps: RK4 refuses a ``dt`` whose grid needs more, DOPRI5 stops
        with status ``step_limit`` when it reaches them.
    check_step : bool, default True
        With RK4, refuse a ``dt`` outside RK4's stability region for the model's fastest
        linear mode at the start state (estimated by the core from a finite-difference
        Jacobian in each phase of the controllers' schedule).
    y0 : array or None
        Initial state (length ``model.n_state``); default the model's own.
    meta : mapping, optional
        Stored in ``Result.meta`` alongside the integration settings.

    Returns
    -------
    maglev.Result
        With ``status`` (completed, or what stopped the run and when) and the core's
        ``diagnostics``; the warnings of :mod:`maglev.warnings` the run deserves are issued
        and kept in ``Result.warnings``.

    Raises
    ------
    maglev.InvalidParameterError
        For a bad setting, naming it (e.g. ``dt`` ≤ 0), or a run that cannot be done as
        asked: a ``dt`` beyond RK4's stability bound, more steps than ``max_steps``, an
        output too large for memory.
    KeyboardInterrupt
        On Ctrl-C during the run (the core polls for signals every 1024 steps).
    """
    if not isinstance(model, Model):
        raise InvalidParameterError(
            f"model = {model!r}: must be a maglev.Model (ModelBuilder.build())"
        )
    if not isinstance(method, str) or method not in ("rk4", "dopri5"):
        raise InvalidParameterError(f'method = {method!r}: must be one of "rk4", "dopri5"')
    dt = positive("dt", dt, "s")
    t_end = positive("t_end", t_end, "s")
    rtol = positive("rtol", rtol, "")
    atol = positive("atol", atol, "")
    for name, value in (("rtol", rtol), ("atol", atol)):
        if value >= 1.0:
            raise InvalidParameterError(f"{name} = {value}: must be < 1")
    max_step = positive("max_step", max_step, "s")
    max_steps = count("max_steps", max_steps)
    if max_steps > 2**63 - 1:
        raise InvalidParameterError(f"max_steps = {max_steps}: must be < 2**63")
    if not isinstance(check_step, bool | np.bool_):
        raise InvalidParameterError(f"check_step = {check_step!r}: must be True or False")
    if y0 is not None:
        try:
            y0 = np.ascontiguousarray(y0, dtype=float)
        except (TypeError, ValueError):
            raise InvalidParameterError(f"y0 = {y0!r}: must be an array of reals") from None
        if y0.shape != (model.n_state,):
            raise InvalidParameterError(
                f"y0: must have shape ({model.n_state},) (model.n_state), got {y0.shape}"
            )
    if method == "dopri5" and t_end / max_step > max_steps:
        raise InvalidParameterError(
            f"max_step = {max_step!r}: must be >= t_end / max_steps = {t_end / max_steps:g} s "
            f"(DOPRI5 would take at least {t_end / max_step:.3g} steps; raise max_steps to "
            "allow more)"
        )
    if method == "dopri5" and rtol < 1e-13:
        raise InvalidParameterError(
            f"rtol = {rtol!r}: must be >= 1e-13 (a tolerance near machine precision cannot be met)"
        )
    if method == "rk4" and t_end / dt > max_steps:
        raise InvalidParameterError(
            f"dt = {dt!r}: must be >= t_end / max_steps = {t_end / max_steps:g} s (RK4 would "
            f"take {t_end / dt:.3g} steps; raise max_steps to allow more)"
        )
    if output_rate is None:
        output_dt = dt * max(1, round(1e-3 / dt)) if method == "rk4" else 1e-3
    else:
        output_dt = 1.0 / positive("output_rate", output_rate, "Hz")
        steps = output_dt / dt
        if method == "rk4" and (round(steps) < 1 or abs(steps - round(steps)) > 1e-6 * steps):
            raise InvalidParameterError(
                f"output_rate = {output_rate} Hz: must be 1/(k·dt) for a whole number k >= 1 "
                f"with RK4 (dt = {dt} s, so e.g. {1.0 / (dt * max(1, round(steps))):g} Hz)"
            )
    raw = model.simulate(
        t_end=t_end,
        dt=dt,
        output_dt=output_dt,
        method=method,
        rtol=rtol,
        atol=atol,
        max_step=max_step,
        max_steps=max_steps,
        check_step=bool(check_step),
        y0=y0,
    )
    info = dict(meta or {})
    info.update(t_end=t_end, dt=dt, output_dt=output_dt, method=method)
    tables = {
        name: text
        for name, text in zip(model.magnet_names, model.force_table_provenance, strict=True)
        if text is not None
    }
    if tables:
        info["force_tables"] = tables
    if method == "dopri5":
        info.update(rtol=rtol, atol=atol)
    body_names = list(model.body_names)
    # The main body (the Result's first) is the first real body: track frames go last.
    frames = [j["body"] for j in model.joint_layout if j["type"] == "track"]
    if frames:
        order = [k for k, b in enumerate(body_names) if b not in frames] + [
            body_names.index(f) for f in frames
        ]
        raw = {
            key: np.asarray(value)[:, order] if key.startswith("body_") else value
            for key, value in raw.items()
        }
        body_names = [body_names[k] for k in order]
    result = Result.from_raw(
        raw,
        model.magnet_names,
        body_names,
        info,
        stop_names=model.stop_names,
        element_names=model.element_names,
        state_names=model.state_names,
    )
    result.model_spec = model.spec
    issue_warnings(result, method=method, dt=dt)
    return result
