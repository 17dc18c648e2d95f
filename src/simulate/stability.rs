//! The step-size check of fixed-step RK4: the model's linear modes at the start state (a
//! finite-difference Jacobian in each phase of the controllers' schedule) against RK4's
//! stability region `|1 + z + z²/2 + z³/6 + z⁴/24| ≤ 1`, `z = λ·dt`.

use nalgebra::{Complex, DMatrix};

use crate::model::Model;
use crate::state::Workspace;

/// The fastest linear mode found and the largest RK4 step that integrates every mode
/// without amplifying it beyond its own growth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepBound {
    /// Eigenvalue of largest modulus among the modes that do not grow fast [1/s].
    pub fastest: Complex<f64>,
    /// Time of the phase (controller schedule) it was found in [s].
    pub time: f64,
    /// Largest stable RK4 step over all phases [s] (`+∞`: no mode limits it).
    pub dt_max: f64,
}

/// RK4's amplification factor at `z = λ·h` exceeds the mode's own, `max(1, |e^z|)`.
fn rk4_amplifies(z: Complex<f64>) -> bool {
    let gain = Complex::new(1.0, 0.0) + z * (1.0 + z * (0.5 + z * (1.0 / 6.0 + z / 24.0)));
    gain.norm() > z.re.exp().max(1.0) * (1.0 + 1e-9)
}

/// Eigenvalues [1/s] of the central-difference Jacobian of `model` at `(t, y)`, with the
/// controllers' modes at `t` and sampled controllers continuous; `None` if the Jacobian is
/// not finite or the eigenvalue iteration fails.
pub fn linear_modes(
    model: &Model,
    t: f64,
    y: &[f64],
    ws: &mut Workspace,
) -> Option<Vec<Complex<f64>>> {
    let n = model.n_state();
    if n == 0 {
        return Some(Vec::new());
    }
    let (mode_time, continuous) = (ws.mode_time, ws.continuous_sampling);
    ws.mode_time = t;
    ws.continuous_sampling = true;
    let mut jacobian = DMatrix::<f64>::zeros(n, n);
    let mut yp = y.to_vec();
    let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
    for j in 0..n {
        let h = 1e-7 * y[j].abs().max(1e-4);
        yp[j] = y[j] + h;
        model.derivative_into(t, &yp, &mut fp, ws);
        yp[j] = y[j] - h;
        model.derivative_into(t, &yp, &mut fm, ws);
        yp[j] = y[j];
        for i in 0..n {
            jacobian[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    ws.mode_time = mode_time;
    ws.continuous_sampling = continuous;
    if jacobian.iter().any(|v| !v.is_finite()) {
        return None;
    }
    nalgebra::linalg::Schur::try_new(jacobian, 1e-12, 10_000)
        .map(|schur| schur.complex_eigenvalues().iter().copied().collect())
}

/// The RK4 step bound of `model` from `y0` over `[0, t_end]`: the linear modes in each
/// phase between the controllers' switching times (at most 8 phases), or `None` if no
/// Jacobian could be formed.
pub fn rk4_step_bound(model: &Model, y0: &[f64], t_end: f64) -> Option<StepBound> {
    let mut switches: Vec<f64> = model
        .magnets
        .iter()
        .filter_map(|m| m.controller.as_ref())
        .flat_map(|c| [c.on_time, c.off_time])
        .filter(|&s| s > 0.0 && s < t_end)
        .collect();
    switches.push(0.0);
    switches.push(t_end);
    switches.sort_by(f64::total_cmp);
    switches.dedup();
    let phases: Vec<f64> = switches
        .windows(2)
        .take(8)
        .map(|pair| 0.5 * (pair[0] + pair[1]))
        .collect();
    step_bound_in(model, y0, &phases)
}

/// The RK4 step bound of `model` at state `y` over the modes of each time in `phases` [s].
pub fn step_bound_in(model: &Model, y0: &[f64], phases: &[f64]) -> Option<StepBound> {
    let mut ws = model.workspace();
    let mut best: Option<StepBound> = None;
    let mut modes_all: Vec<Complex<f64>> = Vec::new();
    for &t in phases {
        let Some(modes) = linear_modes(model, t, y0, &mut ws) else {
            continue;
        };
        // Modes growing faster than they turn are physical instabilities, not stiffness.
        for &lambda in modes.iter().filter(|l| l.re <= 0.1 * l.norm()) {
            modes_all.push(lambda);
            if best.is_none_or(|b| lambda.norm() > b.fastest.norm()) {
                best = Some(StepBound {
                    fastest: lambda,
                    time: t,
                    dt_max: f64::INFINITY,
                });
            }
        }
    }
    let mut bound = best?;
    let fastest = bound.fastest.norm();
    if fastest > 0.0 {
        let stable = |h: f64| !modes_all.iter().any(|&l| rk4_amplifies(l * h));
        // Beyond 3/|λ| every mode of that modulus leaves RK4's region (it ends at 2.83).
        let (mut lo, mut hi) = (0.0, 3.0 / fastest);
        if stable(hi) {
            lo = hi;
        }
        for _ in 0..60 {
            if hi - lo <= 1e-6 * hi {
                break;
            }
            let mid = 0.5 * (lo + hi);
            if stable(mid) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        bound.dt_max = lo;
    }
    Some(bound)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rk4_region_ends_where_the_closed_forms_say() {
        // Real axis: the region ends at z = −2.7853; imaginary axis: at |z| = 2√2.
        assert!(!rk4_amplifies(Complex::new(-2.78, 0.0)));
        assert!(rk4_amplifies(Complex::new(-2.79, 0.0)));
        assert!(!rk4_amplifies(Complex::new(0.0, 2.82)));
        assert!(rk4_amplifies(Complex::new(0.0, 2.84)));
        // A growing mode is integrated with (slightly less than) its own growth.
        assert!(!rk4_amplifies(Complex::new(0.5, 0.0)));
        assert!(!rk4_amplifies(Complex::new(3.0, 0.0)));
    }
}
