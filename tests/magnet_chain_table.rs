//! The force-table law inside the magnet chain: a table sampled from the analytic EM-PM
//! law flies the same closed-loop runs as the law itself (PD on a current driver, state
//! feedback on a voltage coil), and a run that leaves the table reports a `table_range`
//! event at the right time and holds the force at the table's edge (no extrapolation).

mod support;

use _maglev::simulate::EventKind;
use _maglev::{simulate, IntegrationParameters, Model, SimOutput};
use serde_json::{json, Value};
use support::*;

const GAP_MIN: f64 = 0.5e-3;
const GAP_MAX: f64 = 8e-3;

/// The analytic law on a grid: 41 currents −10 … 10 A, 61 gaps 0.5 … 8 mm uniform in
/// `log(c + c_pm)`; lift and flux linkage (with the leakage term).
fn table_law() -> Value {
    let current: Vec<f64> = (0..41).map(|k| -10.0 + 0.5 * k as f64).collect();
    let n_gap = 61;
    let (b0, b1) = (GAP_MIN + C_PM, GAP_MAX + C_PM);
    let mut gap: Vec<f64> = (0..n_gap)
        .map(|k| b0 * (b1 / b0).powf(k as f64 / (n_gap - 1) as f64) - C_PM)
        .collect();
    (gap[0], gap[n_gap - 1]) = (GAP_MIN, GAP_MAX);
    let law = EmPm::plain();
    let (mut lift, mut flux) = (Vec::new(), Vec::new());
    for &i in &current {
        for &c in &gap {
            lift.push(law.lift(i, c, 0.0));
            flux.push(law.flux(i, c, 0.0));
        }
    }
    json!({"type": "table", "current": current, "gap": gap, "lift": lift,
           "flux_linkage": flux, "provenance": "EM-PM law, test grid"})
}

fn current_driver() -> Value {
    json!({"type": "current", "cutoff": 500.0, "current_limit": 10.0})
}

fn run(model: &Model, dt: f64, output_dt: f64, t_end: f64) -> SimOutput {
    let params = IntegrationParameters {
        dt,
        t_end,
        output_dt,
        ..Default::default()
    };
    simulate(model, &params, None).unwrap()
}

fn max_difference(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn table_of_the_law_flies_like_the_law_pd_current_driver() {
    let mass = balanced_mass(C0);
    let (k_p, k_d) = pd_gains(mass, 40.0, 0.7);
    let model = |law: Value| {
        let magnet = json!({
            "name": "m", "body": "car", "rail": "rail", "position": [0.0, 0.0, 0.0],
            "length": 0.1, "law": law, "coil": current_driver(),
            "controller": {"type": "pd", "k_p": k_p, "k_d": k_d, "i_bias": 0.0,
                           "reference": {"times": [0.05, 0.15, 0.3, 0.4],
                                         "values": [C0, 3.6e-3, 3.6e-3, C0]}}
        });
        Model::from_json(&prismatic_spec(mass, C0, 0.0, magnet).to_string()).unwrap()
    };
    let analytic = run(&model(empm_law(None)), 1e-4, 1e-3, 0.5);
    let table = run(&model(table_law()), 1e-4, 1e-3, 0.5);
    assert!(
        analytic.events.is_empty() && table.events.is_empty(),
        "{:?} {:?}",
        analytic.events,
        table.events
    );
    let gap_range = analytic
        .gap
        .iter()
        .fold((1.0_f64, 0.0_f64), |(lo, hi), &g| (lo.min(g), hi.max(g)));
    let d_gap = max_difference(&analytic.gap, &table.gap);
    let d_current = max_difference(&analytic.current, &table.current);
    let d_force = max_difference(&analytic.force, &table.force);
    println!(
        "PD, current driver, gap {:.3}–{:.3} mm: table vs law max |Δgap| = {d_gap:.3e} m, \
         |Δi| = {d_current:.3e} A, |ΔF| = {d_force:.3e} N",
        gap_range.0 * 1e3,
        gap_range.1 * 1e3
    );
    assert!(gap_range.1 - gap_range.0 > 1e-3, "the run moves");
    assert!(d_gap < 1e-8, "{d_gap}");
}

#[test]
fn table_of_the_law_flies_like_the_law_voltage_coil() {
    // The table's flux linkage gives the inductance and the back-EMF.
    let mass = balanced_mass(C0);
    let resistance = 2.0;
    let (k_gap, k_gap_rate, k_current) = state_feedback_gains(mass, resistance, 60.0);
    let model = |law: Value| {
        let magnet = json!({
            "name": "m", "body": "car", "rail": "rail", "position": [0.0, 0.0, 0.0],
            "length": 0.1, "law": law,
            "coil": {"type": "voltage", "resistance": resistance, "supply_voltage": 48.0},
            "controller": {"type": "state_feedback", "k_gap": k_gap,
                           "k_gap_rate": k_gap_rate, "k_current": k_current,
                           "u_bias": 0.0, "i_bias": 0.0, "reference": hold(C0)}
        });
        Model::from_json(&prismatic_spec(mass, 3.5e-3, 0.0, magnet).to_string()).unwrap()
    };
    let analytic = run(&model(empm_law(None)), 5e-5, 1e-3, 0.3);
    let table = run(&model(table_law()), 5e-5, 1e-3, 0.3);
    assert!(
        analytic.events.is_empty() && table.events.is_empty(),
        "{:?} {:?}",
        analytic.events,
        table.events
    );
    let d_gap = max_difference(&analytic.gap, &table.gap);
    let d_current = max_difference(&analytic.current, &table.current);
    let d_voltage = max_difference(&analytic.voltage, &table.voltage);
    println!(
        "state feedback, voltage coil: table vs law max |Δgap| = {d_gap:.3e} m, \
         |Δi| = {d_current:.3e} A, |Δu| = {d_voltage:.3e} V"
    );
    assert!(d_gap < 1e-8, "{d_gap}");
}

#[test]
fn leaving_the_table_reports_table_range_and_holds_the_edge_force() {
    // No controller, no current: the attraction at 7 mm (≈ 231 N) cannot carry the body
    // (≈ 700 N), which falls away from the rail past the table's last gap knot, 8 mm.
    let mass = balanced_mass(C0);
    let magnet = json!({
        "name": "m", "body": "car", "rail": "rail", "position": [0.0, 0.0, 0.0],
        "length": 0.1, "law": table_law(), "coil": current_driver()
    });
    let model = Model::from_json(&prismatic_spec(mass, 7e-3, 0.0, magnet).to_string()).unwrap();
    let dt = 1e-4;
    let out = run(&model, dt, dt, 0.04);
    let ranges: Vec<_> = out
        .events
        .iter()
        .filter(|e| e.kind == EventKind::TableRange)
        .collect();
    println!("events: {:?}", out.events);
    assert_eq!(ranges.len(), 1, "{:?}", out.events);
    assert_eq!(ranges[0].element, "m.gap");
    // The first state beyond the last knot is where the event is reported.
    let first_out = out.gap.iter().position(|&g| g > GAP_MAX).unwrap();
    let (t0, t1) = (out.t[first_out - 1], out.t[first_out]);
    let w = (GAP_MAX - out.gap[first_out - 1]) / (out.gap[first_out] - out.gap[first_out - 1]);
    let crossing = t0 + w * (t1 - t0);
    println!(
        "gap crosses {GAP_MAX:e} m at {crossing:.6} s; table_range at {:.6} s",
        ranges[0].time
    );
    assert!(
        (ranges[0].time - t1).abs() < 1e-12,
        "{} vs {t1}",
        ranges[0].time
    );
    assert!(crossing <= ranges[0].time && ranges[0].time - crossing < dt);
    assert!(out.current.iter().all(|&i| i == 0.0));

    // Inside: the law; beyond: the edge value, constant (the analytic law would fall on).
    let edge = force(0.0, GAP_MAX);
    for (n, (&g, &f)) in out.gap.iter().zip(&out.force).enumerate() {
        if g <= GAP_MAX {
            assert!(
                (f - force(0.0, g)).abs() < 1e-6 * f,
                "inside, t = {}",
                out.t[n]
            );
        } else {
            assert!((f - edge).abs() < 1e-9 * edge, "beyond: {f} vs edge {edge}");
        }
    }
    let last = out.gap.len() - 1;
    let extrapolated = force(0.0, out.gap[last]);
    println!(
        "  gap at the end {:.4} mm: force {:.3} N = edge {edge:.3} N (the law: {extrapolated:.3} N)",
        out.gap[last] * 1e3,
        out.force[last]
    );
    assert!(out.gap[last] > GAP_MAX + 1e-3 && extrapolated < 0.9 * edge);
    // The body's acceleration beyond the edge is (F_edge − m g)/m.
    let accel = out.body_acceleration[3 * last + 2];
    let want = edge / mass - G;
    assert!(
        (accel - want).abs() < 1e-9 * want.abs(),
        "{accel} vs {want}"
    );
}

#[test]
fn starting_beyond_the_current_range_reports_at_once() {
    // 12 A in a table that ends at 10 A: reported at t = 0 as `m.current`, the force held
    // at the 10 A edge until the current decays into the table.
    let mass = balanced_mass(C0);
    let magnet = json!({
        "name": "m", "body": "car", "rail": "rail", "position": [0.0, 0.0, 0.0],
        "length": 0.1, "law": table_law(), "coil": current_driver(), "initial_current": 12.0
    });
    let spec = prismatic_spec(mass, 6e-3, 0.0, magnet);
    let model = Model::from_json(&spec.to_string()).unwrap();
    let out = run(&model, 1e-5, 1e-5, 2e-3);
    println!("events: {:?}", out.events);
    let first = &out.events[0];
    assert_eq!(
        (first.kind, first.element.as_str(), first.time),
        (EventKind::TableRange, "m.current", 0.0)
    );
    for (n, &i) in out.current.iter().enumerate() {
        let g = out.gap[n];
        let expected = force(i.min(10.0), g);
        assert!(
            (out.force[n] - expected).abs() < 1e-6 * expected,
            "i = {i}: {} vs {expected}",
            out.force[n]
        );
    }
}
