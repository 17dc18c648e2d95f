//! Shared helpers of the magnet-chain integration tests: an independent EM-PM law (lift,
//! guidance, flux linkage and co-energy written out by hand), the single-magnet plant and
//! its controller designs, model specs, and quadrature.
#![allow(dead_code)]

use std::f64::consts::PI;

use serde_json::{json, Value};

/// EM-PM hybrid law constants (seed 001): `F = k (i + i_pm)² / (c + c_pm)²`.
pub const K: f64 = 2.4639e-4;
/// Permanent-magnet bias current [A].
pub const I_PM: f64 = 9.1;
/// Permanent-magnet bias gap [m].
pub const C_PM: f64 = 2.4e-3;
/// Leakage inductance [H].
pub const L_SIGMA: f64 = 0.01;
/// Standard gravity [m/s²] (the model's default).
pub const G: f64 = 9.80665;
/// Operating gap [m].
pub const C0: f64 = 3e-3;

/// The EM-PM law from its co-energy, written independently of `src/magnet/law.rs`:
/// `W′(i, c, y) = k a² g(b, y) / (b w) + ½ L_σ i²` with `a = i + i_pm`, `b = c + c_pm` and
/// the overlap factor `g = w − (2/π)(y atan(y/b) − (b/2) ln(1 + y²/b²))` (`g/w = 1` without
/// a pole width). Lift `= −∂W′/∂c`, guidance `= ∂W′/∂y`, flux linkage `ψ = ∂W′/∂i`.
#[derive(Debug, Clone, Copy)]
pub struct EmPm {
    /// Pole width [m]; `None`: no lateral dependence.
    pub pole_width: Option<f64>,
    /// Share of the whole magnet (`1/N` for one of N segments).
    pub share: f64,
}

impl EmPm {
    /// The whole magnet without lateral dependence.
    pub fn plain() -> Self {
        Self {
            pole_width: None,
            share: 1.0,
        }
    }

    /// `(g/w, ∂(g/w)/∂b, ∂(g/w)/∂y)`.
    fn overlap(&self, b: f64, y: f64) -> (f64, f64, f64) {
        match self.pole_width {
            None => (1.0, 0.0, 0.0),
            Some(w) => {
                let r = y / b;
                let g = w - (2.0 / PI) * (y * r.atan() - 0.5 * b * (r * r).ln_1p());
                (
                    g / w,
                    (r * r).ln_1p() / (PI * w),
                    -(2.0 / PI) * r.atan() / w,
                )
            }
        }
    }

    /// Co-energy [J].
    pub fn coenergy(&self, i: f64, c: f64, y: f64) -> f64 {
        let (a, b) = (i + I_PM, c + C_PM);
        let (h, _, _) = self.overlap(b, y);
        self.share * (K * a * a * h / b + 0.5 * L_SIGMA * i * i)
    }

    /// Flux linkage [Wb].
    pub fn flux(&self, i: f64, c: f64, y: f64) -> f64 {
        let (a, b) = (i + I_PM, c + C_PM);
        let (h, _, _) = self.overlap(b, y);
        self.share * (2.0 * K * a * h / b + L_SIGMA * i)
    }

    /// Magnetic field energy `W = i ψ − W′` [J].
    pub fn energy(&self, i: f64, c: f64, y: f64) -> f64 {
        i * self.flux(i, c, y) - self.coenergy(i, c, y)
    }

    /// Lift (attraction towards the rail) [N].
    pub fn lift(&self, i: f64, c: f64, y: f64) -> f64 {
        let (a, b) = (i + I_PM, c + C_PM);
        let (h, h_b, _) = self.overlap(b, y);
        // −∂/∂b (k a² h / b) = k a² (h / b² − h_b / b).
        self.share * K * a * a * (h / (b * b) - h_b / b)
    }

    /// Guidance (force along +lateral) [N].
    pub fn guidance(&self, i: f64, c: f64, y: f64) -> f64 {
        let (a, b) = (i + I_PM, c + C_PM);
        let (_, _, h_y) = self.overlap(b, y);
        self.share * K * a * a * h_y / b
    }

    /// Incremental inductance `∂ψ/∂i` [H].
    pub fn inductance(&self, c: f64, y: f64) -> f64 {
        let b = c + C_PM;
        let (h, _, _) = self.overlap(b, y);
        self.share * (2.0 * K * h / b + L_SIGMA)
    }

    /// `∂ψ/∂c` [Wb/m] (central difference of [`EmPm::flux`]; only for sensitivity estimates).
    pub fn flux_d_gap(&self, i: f64, c: f64, y: f64) -> f64 {
        let h = 1e-9;
        (self.flux(i, c + h, y) - self.flux(i, c - h, y)) / (2.0 * h)
    }
}

/// Force [N] of the whole plain magnet.
pub fn force(i: f64, c: f64) -> f64 {
    EmPm::plain().lift(i, c, 0.0)
}

/// Mass [kg] the plain magnet carries at `gap` with zero current.
pub fn balanced_mass(gap: f64) -> f64 {
    force(0.0, gap) / G
}

/// Linearisation of the plain magnet at `(0 A, C0)` carrying `mass`: `(k_c, k_i, L)`.
pub fn linearisation() -> (f64, f64, f64) {
    let (a, b) = (I_PM, C0 + C_PM);
    let f = K * a * a / (b * b);
    (2.0 * f / b, 2.0 * K * a / (b * b), 2.0 * K / b + L_SIGMA)
}

/// State-feedback gains `(k_gap, k_gap_rate, k_current)` [V/m, V·s/m, V/A] placing the
/// three closed-loop poles of the linearised magnet (`m δc̈ = k_c δc − k_i δi`,
/// `L δi̇ = δu − R δi + k_i δċ`) at `−p`, for the law
/// `u = −k_gap δc − k_gap_rate δċ − k_current δi`. The closed loop's characteristic
/// polynomial is `s³ + d s² + (β (k_i − k_gap_rate)/L − α) s − (α d + β k_gap / L)` with
/// `α = k_c/m`, `β = k_i/m`, `d = (R + k_current)/L`; matched to `(s + p)³`.
pub fn state_feedback_gains(mass: f64, resistance: f64, p: f64) -> (f64, f64, f64) {
    let (k_c, k_i, l) = linearisation();
    let (alpha, beta) = (k_c / mass, k_i / mass);
    let d = 3.0 * p;
    let k_current = d * l - resistance;
    let k_gap_rate = k_i - l * (3.0 * p * p + alpha) / beta;
    let k_gap = -l * (p * p * p + alpha * d) / beta;
    (k_gap, k_gap_rate, k_current)
}

/// PD gains `(k_p, k_d)` [A/m, A·s/m] of the current-commanded magnet
/// (`m s² + k_i k_d s + k_i k_p − k_c`) for natural frequency `omega` and damping `zeta`.
pub fn pd_gains(mass: f64, omega: f64, zeta: f64) -> (f64, f64) {
    let (k_c, k_i, _) = linearisation();
    (
        (mass * omega * omega + k_c) / k_i,
        2.0 * zeta * omega * mass / k_i,
    )
}

/// The EM-PM law spec, with an optional pole width.
pub fn empm_law(pole_width: Option<f64>) -> Value {
    let mut law = json!({"type": "empm", "k": K, "i_pm": I_PM, "c_pm": C_PM,
                         "leakage_inductance": L_SIGMA});
    if let Some(w) = pole_width {
        law["pole_width"] = json!(w);
    }
    law
}

/// A constant gap reference.
pub fn hold(gap: f64) -> Value {
    json!({"times": [0.0], "values": [gap]})
}

/// One body of `mass` on a vertical prismatic joint under a flat rail at `z = 0` (the
/// gap is `−z` of the body origin, where `magnet` sits), starting at `gap0` with gap
/// rate `gap_rate0`.
pub fn prismatic_spec(mass: f64, gap0: f64, gap_rate0: f64, magnet: Value) -> Value {
    json!({
        "bodies": [{
            "name": "car", "mass": mass,
            "inertia": [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            "joint": {"type": "prismatic", "axis": [0.0, 0.0, 1.0],
                      "q0": [-gap0], "v0": [-gap_rate0]}
        }],
        "rails": [{"name": "rail"}],
        "magnets": [magnet]
    })
}

/// Composite Simpson's rule over equally spaced samples (an odd number of them).
pub fn simpson(h: f64, f: &[f64]) -> f64 {
    assert!(
        f.len() >= 3 && f.len() % 2 == 1,
        "Simpson needs an odd number of samples, got {}",
        f.len()
    );
    let n = f.len() - 1;
    let mut s = f[0] + f[n];
    for (k, v) in f.iter().enumerate().take(n).skip(1) {
        s += if k % 2 == 1 { 4.0 * v } else { 2.0 * v };
    }
    s * h / 3.0
}

/// Column `k` of a row-major `(n, width)` buffer.
pub fn column(buffer: &[f64], width: usize, k: usize) -> Vec<f64> {
    buffer.chunks(width).map(|row| row[k]).collect()
}
