"""Running a compiled model: integration settings in, a :class:`maglev.Result` out."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from maglev._maglev import InvalidParameterError, Model
from maglev._validate import positive
from maglev.result import Result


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
    y0 : array or None
        Initial state (length ``model.n_state``); default the model's own.
    meta : mapping, optional
        Stored in ``Result.meta`` alongside the integration settings.

    Raises
    ------
    maglev.InvalidParameterError
        For a bad setting, naming it (e.g. ``dt`` ≤ 0).
    """
    dt = positive("dt", dt, "s")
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
        y0=None if y0 is None else np.ascontiguousarray(y0, dtype=float),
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
    return Result.from_raw(
        raw,
        model.magnet_names,
        body_names,
        info,
        stop_names=model.stop_names,
        element_names=model.element_names,
        state_names=model.state_names,
    )
