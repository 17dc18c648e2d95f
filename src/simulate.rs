//! The time loop: integrates a [`Model`], samples its outputs at a fixed rate and reports
//! events (touchdown, lift-off, rail contact, collision, instability) with their times.

mod diagnostics;
mod events;
mod record;
pub mod stability;

use crate::error::{check_positive, MaglevError, Result};
use crate::integrate::{Dopri5, Rk4};
use crate::model::Model;
use crate::state::Workspace;
pub use diagnostics::{
    Diagnostics, ANGULAR_SPEED_BOUND, CURRENT_BOUND_FACTOR, GAP_BOUND, SPEED_BOUND,
};
pub use events::{Event, EventKind, MAX_EVENTS};
pub use record::{RunStatus, SimOutput};
pub use stability::StepBound;

use events::EventMonitor;
use record::Recorder;

/// Integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Classical RK4 with the fixed step `dt`.
    Rk4,
    /// Adaptive Dormand–Prince 5(4) with dense output; `dt` is the first step tried.
    Dopri5,
}

impl std::str::FromStr for Method {
    type Err = MaglevError;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "rk4" => Ok(Method::Rk4),
            "dopri5" => Ok(Method::Dopri5),
            other => Err(MaglevError::parameter(
                "method",
                format!("{other:?}"),
                "one of \"rk4\", \"dopri5\"",
            )),
        }
    }
}

/// How to run a simulation (rapier's `IntegrationParameters` style: every field with its
/// unit and default).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntegrationParameters {
    /// Integration method; default [`Method::Rk4`].
    pub method: Method,
    /// RK4 step, or the first step of DOPRI5 [s]; default 1e-3.
    pub dt: f64,
    /// End time [s]; the run starts at 0; default 10.
    pub t_end: f64,
    /// Output sample interval [s]; a multiple of `dt` for RK4; default 1e-3.
    pub output_dt: f64,
    /// DOPRI5 relative tolerance; default 1e-6.
    pub rtol: f64,
    /// DOPRI5 absolute tolerance [state units]; default 1e-9.
    pub atol: f64,
    /// DOPRI5 largest step [s]; default 0.01.
    pub max_step: f64,
    /// Most steps a run may take: RK4 refuses a grid with more up front, DOPRI5 stops
    /// with a `step_limit` event; default 1e8.
    pub max_steps: u64,
    /// Largest output a run may hold [bytes]; a run needing more is refused up front;
    /// default 4 GiB.
    pub max_output_bytes: f64,
    /// Refuse an RK4 step outside the stability region of the model's fastest linear mode
    /// at the start state (see [`stability::rk4_step_bound`]); false: the bound is only
    /// reported in the diagnostics; default true.
    pub check_step: bool,
}

/// Accepted steps between two polls of the caller's interrupt check.
pub const INTERRUPT_STRIDE: u64 = 1024;

impl Default for IntegrationParameters {
    fn default() -> Self {
        Self {
            method: Method::Rk4,
            dt: 1e-3,
            t_end: 10.0,
            output_dt: 1e-3,
            rtol: 1e-6,
            atol: 1e-9,
            max_step: 0.01,
            max_steps: 100_000_000,
            max_output_bytes: 4.0 * (1u64 << 30) as f64,
            check_step: true,
        }
    }
}

impl IntegrationParameters {
    /// Checks every field; for RK4 returns the output decimation (steps per sample).
    pub fn validate(&self) -> Result<usize> {
        check_positive("dt", self.dt, "s")?;
        check_positive("t_end", self.t_end, "s")?;
        check_positive("output_dt", self.output_dt, "s")?;
        if self.output_dt > self.t_end {
            return Err(MaglevError::parameter(
                "output_dt",
                self.output_dt,
                format!("<= t_end = {} s", self.t_end),
            ));
        }
        if self.t_end / self.dt > 1e10 {
            return Err(MaglevError::parameter(
                "dt",
                self.dt,
                format!("> t_end / 1e10 = {:e} s", self.t_end / 1e10),
            ));
        }
        match self.method {
            Method::Rk4 => {
                let ratio = self.output_dt / self.dt;
                let decimation = ratio.round();
                if decimation < 1.0 || (ratio - decimation).abs() > 1e-6 * ratio {
                    return Err(MaglevError::parameter(
                        "output_dt",
                        self.output_dt,
                        format!("an integer multiple of dt = {} s", self.dt),
                    ));
                }
                Ok(decimation as usize)
            }
            Method::Dopri5 => {
                for (name, v) in [("rtol", self.rtol), ("atol", self.atol)] {
                    if !(v.is_finite() && v > 0.0 && v < 1.0) {
                        return Err(MaglevError::parameter(name, v, "finite, > 0 and < 1"));
                    }
                }
                check_positive("max_step", self.max_step, "s")?;
                Ok(1)
            }
        }
    }
}

/// Runs `model` from `y0` (default: the model's initial state) over `[0, t_end]`.
///
/// Invalid parameters are errors; a run that becomes unstable or hits the rail is not: it
/// stops there and says so in [`SimOutput::status`] and [`SimOutput::events`].
pub fn simulate(
    model: &Model,
    params: &IntegrationParameters,
    y0: Option<&[f64]>,
) -> Result<SimOutput> {
    simulate_with(model, params, y0, &mut || false)
}

/// [`simulate`], polling `interrupt` every [`INTERRUPT_STRIDE`] accepted steps: when it
/// returns `true` the run stops with an `interrupted` event and status.
pub fn simulate_with(
    model: &Model,
    params: &IntegrationParameters,
    y0: Option<&[f64]>,
    interrupt: &mut dyn FnMut() -> bool,
) -> Result<SimOutput> {
    let decimation = params.validate()?;
    check_sampling(model, params)?;
    let mut y = match y0 {
        Some(y0) => {
            model.check_state("y0", y0)?;
            y0.to_vec()
        }
        None => model.initial_state().to_vec(),
    };
    model.project_inplace(&mut y);
    let n_samples = (params.t_end / params.output_dt + 1e-9).floor() as usize + 1;
    check_output_size(model, params, n_samples)?;
    let step_bound = match params.method {
        Method::Rk4 => check_rk4_step(model, params, &y)?,
        Method::Dopri5 => None,
    };
    let mut ws = model.workspace();
    let mut recorder = Recorder::new(model, n_samples);
    let breakpoints: Vec<f64> = model
        .breakpoints()
        .iter()
        .copied()
        .filter(|&b| b > 0.0 && b < params.t_end)
        .collect();

    ws.mode_time = 0.5 * params.dt.min(params.t_end);
    model.sample_inplace(0.0, &mut y, &mut ws);
    recorder.record(model, 0.0, &y, &mut ws);
    let mut monitor = EventMonitor::new(model, &ws);
    if let Some(bound) = step_bound {
        monitor.diagnostics.set_step_bound(&bound);
    }
    let mut loop_state = Loop {
        model,
        params,
        breakpoints: &breakpoints,
        interrupt,
    };
    match params.method {
        Method::Rk4 => loop_state.rk4(decimation, &mut y, &mut ws, &mut recorder, &mut monitor),
        Method::Dopri5 => loop_state.dopri5(&mut y, &mut ws, &mut recorder, &mut monitor),
    }
    if let Some(t) = monitor.diverged_at() {
        recorder.discard_from(t);
    }
    if params.method == Method::Rk4 {
        check_first_contact(model, &mut monitor);
    }
    Ok(recorder.finish(monitor.finish(), params.t_end))
}

/// The step bound at the run's first contact after the start (contacts are the stiffest
/// modes, and a start clear of the stops does not show them).
fn check_first_contact(model: &Model, monitor: &mut EventMonitor) {
    let Some((y, t, element)) = monitor.diagnostics.first_contact() else {
        return;
    };
    let name = match element {
        diagnostics::Element::GapStop(s) => model.stops[s].name.clone(),
        diagnostics::Element::EndStop(k) => model.elements[k].name.clone(),
    };
    let bound = stability::step_bound_in(model, y, &[t]);
    monitor.diagnostics.set_contact_bound(&name, bound.as_ref());
}

/// Sample periods must fit the run: at most once per run, and few enough instants.
fn check_sampling(model: &Model, params: &IntegrationParameters) -> Result<()> {
    if let Some(&period) = model.sample_periods().last() {
        if period > params.t_end {
            return Err(MaglevError::parameter(
                "sample_period",
                period,
                format!(
                    "<= t_end = {:?} s (a controller sampled once at most)",
                    params.t_end
                ),
            ));
        }
    }
    if let Some(&period) = model.sample_periods().first() {
        // Every sample instant is an integrator step: bound their number, and keep the
        // instants apart in floating point (k·T must advance at t_end).
        let samples = params.t_end / period;
        if samples > params.max_steps as f64 || period < 1e-12 * params.t_end.max(1.0) {
            return Err(MaglevError::parameter(
                "sample_period",
                period,
                format!(
                    ">= t_end / max_steps = {:e} s and >= 1e-12 · t_end (every sample instant \
                     is an integrator step)",
                    params.t_end / params.max_steps as f64
                ),
            ));
        }
    }
    Ok(())
}

/// Refuses a run whose output would exceed `max_output_bytes`, with the size it needs.
fn check_output_size(model: &Model, params: &IntegrationParameters, n: usize) -> Result<()> {
    let (nm, ns, nb, ne) = (
        model.magnets.len(),
        model.stops.len(),
        model.tree.bodies.len(),
        model.elements.len(),
    );
    let width = 1 + model.n_state() + 8 * nm + ns + 6 * ne + 19 * nb;
    let bytes = n as f64 * width as f64 * 8.0;
    if bytes > params.max_output_bytes {
        const GIB: f64 = (1u64 << 30) as f64;
        return Err(MaglevError::parameter(
            "t_end",
            params.t_end,
            format!(
                "short enough for the output to fit: {n:.3e} samples (output_dt = {:e} s) of \
                 {width} values need {:.3} GiB, more than the {:.3} GiB allowed; shorten the \
                 run or raise output_dt",
                params.output_dt,
                bytes / GIB,
                params.max_output_bytes / GIB
            ),
        ));
    }
    Ok(())
}

/// RK4: the grid must fit `max_steps`, and `dt` must lie inside the stability region of
/// the model's fastest linear mode at the start (when `check_step`; the bound is returned
/// for the diagnostics either way).
fn check_rk4_step(
    model: &Model,
    params: &IntegrationParameters,
    y0: &[f64],
) -> Result<Option<StepBound>> {
    let grid = (params.t_end / params.dt).ceil();
    if grid > params.max_steps as f64 {
        return Err(MaglevError::parameter(
            "dt",
            params.dt,
            format!(
                ">= t_end / max_steps = {:e} s (RK4 would take {grid:e} steps, more than \
                 max_steps = {})",
                params.t_end / params.max_steps as f64,
                params.max_steps
            ),
        ));
    }
    let bound = stability::rk4_step_bound(model, y0, params.t_end);
    if let (Some(b), true) = (bound, params.check_step) {
        if params.dt > b.dt_max {
            return Err(MaglevError::parameter(
                "dt",
                params.dt,
                format!(
                    "<= {:.3e} s: beyond it RK4 is unstable for the model's fastest mode \
                     (eigenvalue {:.4e} {:+.4e}i 1/s at the start state, phase at t = {:.3} s); \
                     use a smaller dt or method \"dopri5\"",
                    b.dt_max, b.fastest.re, b.fastest.im, b.time
                ),
            ));
        }
    }
    Ok(bound)
}

/// What both time loops share.
struct Loop<'a> {
    model: &'a Model,
    params: &'a IntegrationParameters,
    breakpoints: &'a [f64],
    interrupt: &'a mut dyn FnMut() -> bool,
}

impl Loop<'_> {
    /// Polls the caller every [`INTERRUPT_STRIDE`] steps; on an interrupt records it.
    fn interrupted(&mut self, n_steps: u64, t: f64, monitor: &mut EventMonitor) -> bool {
        if n_steps % INTERRUPT_STRIDE != 0 || !(self.interrupt)() {
            return false;
        }
        monitor.stop(
            t,
            EventKind::Interrupted,
            "caller",
            "interrupted by the caller".to_string(),
        );
        true
    }
}

impl Loop<'_> {
    /// Fixed-step RK4 on the grid `k·dt`, splitting a step at any breakpoint inside it.
    /// Events of the state reached by a step are checked on the next step's first stage.
    fn rk4(
        &mut self,
        decimation: usize,
        y: &mut [f64],
        ws: &mut Workspace,
        recorder: &mut Recorder,
        monitor: &mut EventMonitor,
    ) {
        let (model, params) = (self.model, self.params);
        let mut rk4 = Rk4::new(model.n_state());
        let dt = params.dt;
        let n_grid = (params.t_end / dt - 1e-9).ceil() as u64;
        let mut next_bp = 0;
        let mut last_checked = 0.0;
        let sampled = !model.sample_periods().is_empty();
        let mut substep =
            |t: f64,
             h: f64,
             y: &mut [f64],
             ws: &mut Workspace,
             (rec, monitor): (&mut Recorder, &mut EventMonitor)| {
                rk4.begin_step(model, t, h, y, ws);
                if t > last_checked && monitor.check(model, last_checked, t, y, ws) {
                    return true;
                }
                last_checked = t;
                rk4.finish_step(model, t, h, y, ws);
                rec.n_steps += 1;
                if sampled {
                    model.sample_inplace(t + h, y, ws);
                }
                false
            };
        for k in 0..n_grid {
            let t0 = k as f64 * dt;
            let t1 = ((k + 1) as f64 * dt).min(params.t_end);
            let mut t = t0;
            while next_bp < self.breakpoints.len() && self.breakpoints[next_bp] <= t0 + 1e-12 * dt {
                next_bp += 1;
            }
            let mut stopped = false;
            loop {
                let breakpoint = self.breakpoints.get(next_bp).copied();
                let target = breakpoint
                    .unwrap_or(f64::INFINITY)
                    .min(model.next_sample_after(t));
                if stopped || target >= t1 - 1e-9 * dt {
                    break;
                }
                stopped = substep(t, target - t, y, ws, (recorder, monitor));
                if !stopped {
                    t = target;
                    if breakpoint == Some(target) {
                        next_bp += 1;
                    }
                }
            }
            stopped = stopped || substep(t, t1 - t, y, ws, (recorder, monitor));
            if stopped {
                // The state at `t` (already recorded if it was an output instant) ends the run.
                if recorder.last_time() < t {
                    recorder.record(model, t, y, ws);
                }
                return;
            }
            if (k + 1) % decimation as u64 == 0 || k + 1 == n_grid {
                ws.mode_time = 0.5 * (t + t1);
                recorder.record(model, t1, y, ws);
            }
            if k + 1 < n_grid && self.interrupted(k + 1, t1, monitor) {
                recorder.record_if_new(model, t1, y, ws);
                return;
            }
        }
        // The final state: the last record evaluated the model there.
        let t_end = params.t_end;
        recorder.record_if_new(model, t_end, y, ws);
        if t_end > last_checked {
            monitor.check(model, last_checked, t_end, y, ws);
        }
    }

    /// Adaptive DOPRI5 stepping exactly onto breakpoints, output by dense interpolation.
    fn dopri5(
        &mut self,
        y: &mut [f64],
        ws: &mut Workspace,
        recorder: &mut Recorder,
        monitor: &mut EventMonitor,
    ) {
        let (model, params) = (self.model, self.params);
        let n = model.n_state();
        let mut solver = Dopri5::new(n, params.rtol, params.atol);
        let mut dense = vec![0.0; n];
        let t_end = params.t_end;
        let mut targets: Vec<f64> = self.breakpoints.to_vec();
        targets.push(t_end);
        let mut target_index = 0;
        let mut next_output = 1usize;
        let n_samples = recorder.capacity();
        let sampled = !model.sample_periods().is_empty();
        let (mut t, mut h) = (0.0, params.dt.min(params.max_step));
        while t < t_end {
            let breakpoint = targets[target_index];
            let target = breakpoint.min(model.next_sample_after(t));
            let hits = t + h >= target - 1e-12 * target.abs().max(1.0);
            let h_step = if hits { target - t } else { h };
            let outcome = solver.try_step(model, t, h_step, y, ws);
            if !outcome.accepted {
                recorder.n_rejected += 1;
                h = outcome.h_next;
                if h.is_nan() || h <= 1e-14 * t.abs().max(1.0) {
                    monitor.stop(
                        t,
                        EventKind::Unstable,
                        "integrator",
                        format!("the step size collapsed to {h:e} s"),
                    );
                    recorder.record_if_new(model, t, y, ws);
                    return;
                }
                continue;
            }
            recorder.n_steps += 1;
            let t1 = if hits { target } else { t + h_step };
            // The last stage evaluated the model at (t1, y_new): check events on it first.
            let stop = monitor.check(model, t, t1, solver.y_new(), ws);
            let mode_time = ws.mode_time;
            let at_end = |t_out: f64| (t_out - t1).abs() <= 1e-12 * t1.abs().max(1.0);
            while next_output < n_samples {
                let t_out = next_output as f64 * params.output_dt;
                // An output at the end of a step that lands on a target waits for the
                // samples taken there (held outputs are right-continuous, as with RK4).
                if t_out > t1 + 1e-12 * t1.abs().max(1.0)
                    || (stop && t_out > t)
                    || (hits && at_end(t_out))
                {
                    break;
                }
                solver.dense_into(((t_out - t) / h_step).clamp(0.0, 1.0), &mut dense);
                model.project_inplace(&mut dense);
                ws.mode_time = mode_time;
                recorder.record(model, t_out, &dense, ws);
                next_output += 1;
            }
            y.copy_from_slice(solver.y_new());
            model.project_inplace(y);
            let t0 = t;
            t = t1;
            if hits {
                if target == breakpoint {
                    target_index += 1;
                }
                if sampled {
                    model.sample_inplace(t, y, ws);
                }
                solver.invalidate();
                let t_out = next_output as f64 * params.output_dt;
                if !stop && next_output < n_samples && at_end(t_out) {
                    ws.mode_time = mode_time;
                    recorder.record(model, t_out, y, ws);
                    next_output += 1;
                }
            }
            h = outcome.h_next.min(params.max_step);
            let limit = recorder.n_steps >= params.max_steps && t < t_end;
            if !stop && !limit && t < t_end && self.interrupted(recorder.n_steps, t, monitor) {
                ws.mode_time = 0.5 * (t0 + t);
                recorder.record_if_new(model, t, y, ws);
                return;
            }
            if stop || limit {
                if limit {
                    monitor.stop(
                        t,
                        EventKind::StepLimit,
                        "integrator",
                        format!(
                            "max_steps = {} steps taken before t_end (stiff model? try a \
                             larger max_steps or RK4 with a small dt)",
                            params.max_steps
                        ),
                    );
                }
                ws.mode_time = 0.5 * (t0 + t);
                recorder.record_if_new(model, t, y, ws);
                return;
            }
        }
        // The final state, also when t_end is not on the output grid (as with RK4).
        if t >= t_end && recorder.last_time() < t_end {
            recorder.record(model, t_end, y, ws);
        }
    }
}
