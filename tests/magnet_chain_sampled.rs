//! Sampled (digital) controllers in the magnet chain, checked from the outside: the held
//! command changes only at the sample instants `k·T` and equals the law evaluated on the
//! state there (RK4 and DOPRI5); the sampled run tends to the continuous one as `T → 0`;
//! a one-sample delay applies on `[kT, (k+1)T)` what was computed at `(k−1)T`; seeded
//! sensor noise is reproducible and has its stated statistics; quantisation rounds the
//! measured gap.

mod support;

use _maglev::{simulate, IntegrationParameters, Method, Model, SimOutput};
use serde_json::{json, Value};
use support::*;

/// Reference gap in these runs [m] and the initial gap [m].
const GAP0: f64 = 3.5e-3;

fn pd() -> (f64, f64) {
    pd_gains(balanced_mass(C0), 40.0, 0.7)
}

/// The PD current command of the law on a measurement (no clipping is reached here).
fn pd_command(gap: f64, rate: f64) -> f64 {
    let (k_p, k_d) = pd();
    k_p * (gap - C0) + k_d * rate
}

/// The gap the PD law must have read to give `command` at a true gap rate `rate`.
fn measured_gap(command: f64, rate: f64) -> f64 {
    let (k_p, k_d) = pd();
    C0 + (command - k_d * rate) / k_p
}

/// The prismatic body with a PD controller on a current driver; `sampling` as given.
fn pd_model(sampling: Option<Value>) -> Model {
    let (k_p, k_d) = pd();
    let mut controller = json!({"type": "pd", "k_p": k_p, "k_d": k_d, "i_bias": 0.0,
                                "reference": hold(C0)});
    if let Some(s) = sampling {
        controller["sampling"] = s;
    }
    let magnet = json!({
        "name": "m", "body": "car", "rail": "rail", "position": [0.0, 0.0, 0.0],
        "length": 0.1, "law": empm_law(None),
        "coil": {"type": "current", "cutoff": 500.0, "current_limit": 10.0},
        "controller": controller
    });
    let spec = prismatic_spec(balanced_mass(C0), GAP0, 0.0, magnet);
    Model::from_json(&spec.to_string()).unwrap()
}

fn rk4(model: &Model, dt: f64, output_dt: f64, t_end: f64) -> SimOutput {
    let params = IntegrationParameters {
        dt,
        t_end,
        output_dt,
        ..Default::default()
    };
    let out = simulate(model, &params, None).unwrap();
    assert!(out.events.is_empty(), "events: {:?}", out.events);
    out
}

fn dopri5(model: &Model, output_dt: f64, t_end: f64) -> SimOutput {
    let params = IntegrationParameters {
        method: Method::Dopri5,
        dt: 1e-4,
        t_end,
        output_dt,
        rtol: 1e-9,
        atol: 1e-12,
        ..Default::default()
    };
    let out = simulate(model, &params, None).unwrap();
    assert!(out.events.is_empty(), "events: {:?}", out.events);
    out
}

/// Sample number of `t` if it is within `1e-9 T` of a multiple of `T`.
fn sample_index(t: f64, period: f64) -> Option<usize> {
    let k = (t / period).round();
    ((t - k * period).abs() <= 1e-9 * period).then_some(k as usize)
}

/// What a held-command history looks like: the output instants where the command
/// changed but that are not sample instants, and the largest deviation of the command on
/// `[kT, (k+1)T)` from `expected(k)` (the law on the state at a sample instant).
struct HeldCheck {
    changes_between_samples: Vec<f64>,
    changes: usize,
    worst: f64,
}

fn check_held(out: &SimOutput, period: f64, expected: impl Fn(usize) -> f64) -> HeldCheck {
    let mut changes_between_samples = Vec::new();
    let mut changes = 0;
    let mut worst: f64 = 0.0;
    for n in 0..out.t.len() {
        let t = out.t[n];
        if n > 0 && out.current_ref[n] != out.current_ref[n - 1] {
            changes += 1;
            if sample_index(t, period).is_none() {
                changes_between_samples.push(t);
            }
        }
        // The interval [kT, (k+1)T) the instant lies in.
        let k = match sample_index(t, period) {
            Some(k) => k,
            None => (t / period).floor() as usize,
        };
        let want = expected(k);
        worst = worst.max((out.current_ref[n] - want).abs() / want.abs().max(1e-3));
    }
    HeldCheck {
        changes_between_samples,
        changes,
        worst,
    }
}

/// Per sample number `k`, the law on the output state at `t = kT` (outputs on a grid
/// that contains every sample instant).
fn law_at_samples(out: &SimOutput, period: f64, mut law: impl FnMut(usize) -> f64) -> Vec<f64> {
    let mut at = Vec::new();
    for (n, &t) in out.t.iter().enumerate() {
        if let Some(k) = sample_index(t, period) {
            assert_eq!(k, at.len(), "every sample instant is an output instant");
            at.push(law(n));
        }
    }
    at
}

fn assert_held(what: &str, out: &SimOutput, period: f64, at_samples: &[f64]) {
    let check = check_held(out, period, |k| at_samples[k]);
    println!(
        "{what}: {} command changes over {} samples, {} between samples {:?}, \
         worst deviation from the law at kT {:.2e}",
        check.changes,
        at_samples.len(),
        check.changes_between_samples.len(),
        &check.changes_between_samples[..check.changes_between_samples.len().min(3)],
        check.worst
    );
    assert!(
        check.changes + 2 >= at_samples.len(),
        "changes at every sample"
    );
    assert!(
        check.changes_between_samples.is_empty(),
        "{what}: command changed between sample instants at {:?}",
        check.changes_between_samples
    );
    assert!(check.worst < 1e-12, "{what}: held command {}", check.worst);
}

#[test]
fn held_command_changes_only_at_sample_instants_rk4() {
    let period = 1e-3;
    let model = pd_model(Some(json!({"period": period})));
    let out = rk4(&model, period / 8.0, period / 8.0, 0.1);
    let at = law_at_samples(&out, period, |n| pd_command(out.gap[n], out.gap_rate[n]));
    assert_held("RK4, PD, T = 1 ms, dt = T/8", &out, period, &at);
}

#[test]
fn held_command_changes_only_at_sample_instants_dopri5() {
    let period = 1e-3;
    let model = pd_model(Some(json!({"period": period})));
    let out = dopri5(&model, period / 8.0, 0.1);
    let at = law_at_samples(&out, period, |n| pd_command(out.gap[n], out.gap_rate[n]));
    assert_held("DOPRI5, PD, T = 1 ms", &out, period, &at);
}

#[test]
fn sampled_state_feedback_holds_its_voltage() {
    // A voltage coil under sampled state feedback: the law reads the coil current too.
    let mass = balanced_mass(C0);
    let resistance = 2.0;
    let (k_gap, k_gap_rate, k_current) = state_feedback_gains(mass, resistance, 60.0);
    let period = 5e-4;
    let magnet = json!({
        "name": "m", "body": "car", "rail": "rail", "position": [0.0, 0.0, 0.0],
        "length": 0.1, "law": empm_law(None),
        "coil": {"type": "voltage", "resistance": resistance, "supply_voltage": 48.0},
        "controller": {"type": "state_feedback", "k_gap": k_gap, "k_gap_rate": k_gap_rate,
                       "k_current": k_current, "u_bias": 0.0, "i_bias": 0.0,
                       "reference": hold(C0), "sampling": {"period": period}}
    });
    let model = Model::from_json(&prismatic_spec(mass, 3.3e-3, 0.0, magnet).to_string()).unwrap();
    let law = |out: &SimOutput, n: usize| {
        -k_gap * (out.gap[n] - C0) - k_gap_rate * out.gap_rate[n] - k_current * out.current[n]
    };
    let out = rk4(&model, period / 5.0, period / 5.0, 0.25);
    let at = law_at_samples(&out, period, |n| law(&out, n));
    assert_held("RK4, state feedback, T = 0.5 ms", &out, period, &at);
    // The held voltage is what the coil gets (no clipping here).
    for (u, r) in out.voltage.iter().zip(&out.current_ref) {
        assert!(r.abs() < 48.0 && u == r, "applied {u} vs held {r}");
    }
    let last = out.gap[out.gap.len() - 1];
    assert!((last - C0).abs() < 1e-5, "it levitates: {last}");
}

#[test]
fn sampled_run_tends_to_the_continuous_one() {
    let (dt, t_end) = (2.5e-5, 0.3);
    let continuous = rk4(&pd_model(None), dt, 1e-3, t_end);
    let excursion = GAP0 - C0;
    let mut errors = Vec::new();
    for period in [4e-4, 2e-4, 1e-4] {
        let out = rk4(&pd_model(Some(json!({"period": period}))), dt, 1e-3, t_end);
        let error = out
            .gap
            .iter()
            .zip(&continuous.gap)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        println!(
            "T = {period:e} s: max |gap − continuous gap| = {error:.4e} m ({:.3} % of the \
             {excursion:e} m excursion)",
            100.0 * error / excursion
        );
        errors.push(error);
    }
    for w in errors.windows(2) {
        let ratio = w[0] / w[1];
        println!("  halving T divides the error by {ratio:.3}");
        assert!(w[1] < w[0], "monotone: {errors:?}");
        assert!((1.6..2.5).contains(&ratio), "first order in T: {errors:?}");
    }
    assert!(errors[2] < 0.01 * excursion, "{errors:?}");
}

#[test]
fn one_sample_delay_applies_the_previous_measurement() {
    let period = 1e-3;
    let model = pd_model(Some(json!({"period": period, "delay": true})));
    let names = &model.layout.names;
    assert_eq!(names[names.len() - 2], "m.held_command");
    assert_eq!(names[names.len() - 1], "m.pending_command");
    let out = rk4(&model, period / 8.0, period / 8.0, 0.1);
    let at = law_at_samples(&out, period, |n| pd_command(out.gap[n], out.gap_rate[n]));
    // On [kT, (k+1)T) the command computed at (k−1)T; on [0, T) the initial held value 0.
    let delayed: Vec<f64> = std::iter::once(0.0)
        .chain(at.iter().copied())
        .take(at.len())
        .collect();
    let check = check_held(&out, period, |k| delayed[k]);
    println!(
        "delay: {} changes, {} between samples, worst {:.2e}; command on [0, T): {}",
        check.changes,
        check.changes_between_samples.len(),
        check.worst,
        out.current_ref[0]
    );
    assert!(check.changes_between_samples.is_empty());
    assert!(check.worst < 1e-12, "delayed command {}", check.worst);
    // And not the undelayed one.
    let undelayed = check_held(&out, period, |k| at[k]);
    assert!(undelayed.worst > 1e-3, "{}", undelayed.worst);
    // The pending state holds the command computed at the last sample.
    let n_state = model.n_state();
    for (n, row) in out.state.chunks(n_state).enumerate() {
        let k = sample_index(out.t[n], period).unwrap_or((out.t[n] / period).floor() as usize);
        let (held, pending) = (row[n_state - 2], row[n_state - 1]);
        assert_eq!(held, out.current_ref[n]);
        assert!((pending - at[k]).abs() < 1e-12 * at[k].abs().max(1.0));
    }
}

/// The gap noise the controller read at each sample, inferred from the held command:
/// `measured − true` gap (outputs at every sample instant).
fn inferred_noise(out: &SimOutput, period: f64) -> Vec<f64> {
    law_at_samples(out, period, |n| {
        measured_gap(out.current_ref[n], out.gap_rate[n]) - out.gap[n]
    })
}

fn mean_std(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, var.sqrt())
}

#[test]
fn sensor_noise_is_seeded_and_has_its_statistics() {
    let (period, sigma, t_end) = (2e-4, 2e-6, 0.2);
    let run = |sampling: Value, dt: f64| rk4(&pd_model(Some(sampling)), dt, period, t_end);
    let noisy = |seed: u64| json!({"period": period, "noise_std": sigma, "seed": seed});
    let a = run(noisy(7), period / 4.0);
    let b = run(noisy(7), period / 4.0);
    let c = run(noisy(8), period / 4.0);
    assert_eq!(a.state, b.state, "same seed, same run bit for bit");
    let differ = a
        .gap
        .iter()
        .zip(&c.gap)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(differ > 1e-8, "another seed, another run: {differ}");
    // noise_std = 0 is no noise at all.
    let quiet = run(
        json!({"period": period, "noise_std": 0.0, "seed": 7}),
        period / 4.0,
    );
    let plain = run(json!({"period": period}), period / 4.0);
    assert_eq!(quiet.state, plain.state);

    let na = inferred_noise(&a, period);
    let nc = inferred_noise(&c, period);
    let (mean, std) = mean_std(&na);
    let lag1 =
        na.windows(2).map(|w| w[0] * w[1]).sum::<f64>() / (na.len() - 1) as f64 / (std * std);
    let cross = na.iter().zip(&nc).map(|(x, y)| x * y).sum::<f64>() / na.len() as f64 / (std * std);
    println!(
        "noise over {} samples: mean {mean:.3e} m, std {std:.4e} m (σ = {sigma:e}), \
         lag-1 correlation {lag1:.3}, seed 7 × seed 8 correlation {cross:.3}; \
         seeds 7/8 runs differ by up to {differ:.3e} m",
        na.len()
    );
    assert!(mean.abs() < 4.0 * sigma / (na.len() as f64).sqrt());
    assert!((std / sigma - 1.0).abs() < 0.1);
    assert!(lag1.abs() < 0.1 && cross.abs() < 0.1);
    // The noise is a function of (seed, sample number) only: another step, same noise.
    let fine = inferred_noise(&run(noisy(7), period / 8.0), period);
    let worst = na
        .iter()
        .zip(&fine)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    println!("  same seed at dt = T/8 vs T/4: noise differs by {worst:.2e} m");
    assert!(worst < 1e-15, "{worst}");
}

#[test]
fn quantisation_rounds_the_measured_gap() {
    let (period, quantum, t_end) = (5e-4, 1e-5, 0.2);
    let out = rk4(
        &pd_model(Some(json!({"period": period, "quantum": quantum}))),
        period / 4.0,
        period / 4.0,
        t_end,
    );
    let mut levels = std::collections::BTreeSet::new();
    let mut off_grid: f64 = 0.0;
    let mut worst_rounding: f64 = 0.0;
    law_at_samples(&out, period, |n| {
        let measured = measured_gap(out.current_ref[n], out.gap_rate[n]);
        let steps = measured / quantum;
        off_grid = off_grid.max((steps - steps.round()).abs());
        worst_rounding = worst_rounding.max((measured - out.gap[n]).abs());
        levels.insert(steps.round() as i64);
        0.0
    });
    println!(
        "quantum {quantum:e} m: measured gaps on the grid to {off_grid:.2e} steps, within \
         {worst_rounding:.3e} m of the true gap, {} distinct levels",
        levels.len()
    );
    assert!(off_grid < 1e-6, "{off_grid}");
    assert!(worst_rounding <= 0.5 * quantum * (1.0 + 1e-9));
    assert!(levels.len() >= 10 && levels.len() < 100);

    // With noise, the noise is added first and then rounded: the same seed's noise (from
    // a noise-only run) plus the true gap, rounded, is what the controller read.
    let sigma = 4e-6;
    let noise_only = rk4(
        &pd_model(Some(
            json!({"period": period, "noise_std": sigma, "seed": 3}),
        )),
        period / 4.0,
        period / 4.0,
        t_end,
    );
    let noise = inferred_noise(&noise_only, period);
    let both = rk4(
        &pd_model(Some(
            json!({"period": period, "noise_std": sigma, "seed": 3, "quantum": quantum}),
        )),
        period / 4.0,
        period / 4.0,
        t_end,
    );
    let mut mismatches = 0;
    let mut k = 0;
    law_at_samples(&both, period, |n| {
        let measured = measured_gap(both.current_ref[n], both.gap_rate[n]);
        let expected = ((both.gap[n] + noise[k]) / quantum).round() * quantum;
        if (measured - expected).abs() > 1e-3 * quantum {
            mismatches += 1;
        }
        k += 1;
        0.0
    });
    println!("  noise then quantisation: {mismatches} of {k} samples differ");
    assert_eq!(mismatches, 0);
}
