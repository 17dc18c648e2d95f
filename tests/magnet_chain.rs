//! The magnet chain against truths from outside the code: the electrical energy balance
//! `∫ u i = ∫ R i² + ΔW + W_mech` of a voltage-driven coil over whole runs (state feedback
//! and PD with an inner current loop; one segment, three segments on a pitching body, the
//! lateral correction, the supply clipping, the linear law), the current limit, the state
//! layout of a chain's parts, and the refusal of specs whose parts do not fit.

mod support;

use _maglev::magnet::law::ForceLawSpec;
use _maglev::magnet::table::TableSpec;
use _maglev::state::StateKind;
use _maglev::{simulate, IntegrationParameters, MaglevError, Model, ModelSpec, SimOutput};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use serde_json::{json, Value};
use support::*;

const R: f64 = 2.0;
const SUPPLY: f64 = 48.0;

/// One pole-face segment at one instant: gap, gap rate, lateral offset and its rate.
#[derive(Debug, Clone, Copy)]
struct SegmentState {
    gap: f64,
    gap_rate: f64,
    lateral: f64,
    lateral_rate: f64,
}

/// The terms of `∫ u i dt = ∫ R i² dt + ΔW + W_mech` over a run [J].
#[derive(Debug)]
struct Balance {
    input: f64,
    resistive: f64,
    stored: f64,
    mechanical: f64,
    /// `Δ Σ_k share k i_pm² / b_k`: what a co-energy without the permanent magnet's own
    /// term, `k ((i + i_pm)² − i_pm²) / b`, leaves unaccounted.
    pm_term: f64,
    /// `∫ i Σ_k ∂ψ_k/∂c (ċ_k − ċ_sensor) dt`: the energy a back-EMF from the sensor's gap
    /// rate alone would misplace (the test's sensitivity to per-segment rates).
    sensor_rate_error: f64,
}

impl Balance {
    fn residual(&self) -> f64 {
        self.input - self.resistive - self.stored - self.mechanical
    }

    fn scale(&self) -> f64 {
        self.input
            .abs()
            .max(self.resistive)
            .max(self.stored.abs())
            .max(self.mechanical.abs())
    }
}

/// The balance of magnet 0 of a run output at every RK4 step (`dt`), the segments of each
/// sample given by `segments(row)` (state row), the sensor's gap rate by `sensor_rate`.
fn balance(
    out: &SimOutput,
    n_state: usize,
    dt: f64,
    law: EmPm,
    segments: impl Fn(&[f64]) -> Vec<SegmentState>,
    sensor_rate: impl Fn(&[f64]) -> f64,
) -> Balance {
    let n = out.t.len();
    for (k, t) in out.t.iter().enumerate() {
        assert!(
            (t - k as f64 * dt).abs() < 1e-9 * dt,
            "output at every step: t[{k}] = {t}"
        );
    }
    let (mut p_in, mut p_r, mut p_mech, mut p_sensor) = (vec![], vec![], vec![], vec![]);
    let (mut w, mut pm) = (vec![], vec![]);
    for (k, row) in out.state.chunks(n_state).enumerate() {
        let (u, i) = (out.voltage[k], out.current[k]);
        p_in.push(u * i);
        p_r.push(R * i * i);
        let segs = segments(row);
        let rate = sensor_rate(row);
        let (mut pw, mut ww, mut pp, mut ps) = (0.0, 0.0, 0.0, 0.0);
        for s in &segs {
            pw += -law.lift(i, s.gap, s.lateral) * s.gap_rate
                + law.guidance(i, s.gap, s.lateral) * s.lateral_rate;
            ww += law.energy(i, s.gap, s.lateral);
            pp += law.share * K * I_PM * I_PM / (s.gap + C_PM);
            ps += i * law.flux_d_gap(i, s.gap, s.lateral) * (s.gap_rate - rate);
        }
        p_mech.push(pw);
        w.push(ww);
        pm.push(pp);
        p_sensor.push(ps);
    }
    Balance {
        input: simpson(dt, &p_in),
        resistive: simpson(dt, &p_r),
        stored: w[n - 1] - w[0],
        mechanical: simpson(dt, &p_mech),
        pm_term: pm[n - 1] - pm[0],
        sensor_rate_error: simpson(dt, &p_sensor),
    }
}

fn run(model: &Model, dt: f64, t_end: f64) -> SimOutput {
    let params = IntegrationParameters {
        dt,
        t_end,
        output_dt: dt,
        ..Default::default()
    };
    let out = simulate(model, &params, None).unwrap();
    assert!(out.events.is_empty(), "events: {:?}", out.events);
    out
}

fn voltage_coil(current_loop_gain: Option<f64>) -> Value {
    let mut coil = json!({"type": "voltage", "resistance": R, "supply_voltage": SUPPLY});
    if let Some(g) = current_loop_gain {
        coil["current_loop_gain"] = json!(g);
    }
    coil
}

fn state_feedback(mass: f64, p: f64) -> Value {
    let (k_gap, k_gap_rate, k_current) = state_feedback_gains(mass, R, p);
    json!({"type": "state_feedback", "k_gap": k_gap, "k_gap_rate": k_gap_rate,
           "k_current": k_current, "u_bias": 0.0, "i_bias": 0.0, "reference": hold(C0)})
}

/// Asserts the balance closes to `tol` of its largest term and prints its terms.
fn assert_closes(what: &str, b: &Balance, tol: f64) {
    let rel = b.residual().abs() / b.scale();
    println!(
        "{what}: ∫ui = {:.9e} J, ∫Ri² = {:.9e} J, ΔW = {:.9e} J, W_mech = {:.9e} J, \
         residual {:.3e} J ({rel:.2e} relative); PM term {:.3e} J, sensor-rate EMF {:.3e} J",
        b.input,
        b.resistive,
        b.stored,
        b.mechanical,
        b.residual(),
        b.pm_term,
        b.sensor_rate_error
    );
    assert!(rel < tol, "{what}: residual {rel:e} relative, {b:?}");
}

/// Prismatic body: the gap is `−s`, its rate `−ṡ`.
fn prismatic_segment(row: &[f64]) -> Vec<SegmentState> {
    vec![SegmentState {
        gap: -row[0],
        gap_rate: -row[1],
        lateral: 0.0,
        lateral_rate: 0.0,
    }]
}

/// The mechanical side on a prismatic body: the magnet's work is the change of kinetic
/// and gravitational potential energy (nothing else acts).
fn assert_mechanical_work(out: &SimOutput, n_state: usize, mass: f64, b: &Balance) {
    let energy = |row: &[f64]| 0.5 * mass * row[1] * row[1] + mass * G * row[0];
    let first = energy(&out.state[..n_state]);
    let last = energy(&out.state[out.state.len() - n_state..]);
    let rel = (last - first - b.mechanical).abs() / b.mechanical.abs();
    println!(
        "  Δ(KE + PE) = {:.9e} J vs W_mech = {:.9e} J ({rel:.2e})",
        last - first,
        b.mechanical
    );
    assert!(rel < 1e-6, "mechanical work {rel:e}");
}

#[test]
fn voltage_coil_energy_balance_state_feedback_prismatic() {
    let mass = balanced_mass(C0);
    let magnet = json!({
        "name": "m", "body": "car", "rail": "rail", "position": [0.0, 0.0, 0.0],
        "length": 0.1, "law": empm_law(None), "coil": voltage_coil(None),
        "controller": state_feedback(mass, 60.0)
    });
    let model = Model::from_json(&prismatic_spec(mass, 3.3e-3, 0.0, magnet).to_string()).unwrap();
    let dt = 2e-5;
    let out = run(&model, dt, 0.2);
    let n = model.n_state();
    let b = balance(&out, n, dt, EmPm::plain(), prismatic_segment, |row| -row[1]);
    let (u_max, i_min) = (
        out.voltage.iter().fold(0.0_f64, |m, u| m.max(u.abs())),
        out.current.iter().fold(0.0_f64, |m, &i| m.min(i)),
    );
    println!("  |u| ≤ {u_max:.2} V, min i = {i_min:.3} A");
    assert!(u_max < SUPPLY, "no clipping: |u| ≤ {u_max}");
    assert!(
        (out.gap[out.gap.len() - 1] - C0).abs() < 1e-6,
        "settles at the reference"
    );
    assert_closes("state feedback, 1 segment", &b, 1e-6);
    // Without the permanent magnet's own term in the co-energy the balance is off by
    // Δ(k i_pm² / b), the change of the permanent magnet's field energy with the gap.
    assert!(b.pm_term.abs() > 1e3 * b.residual().abs());
    assert_mechanical_work(&out, n, mass, &b);
}

#[test]
fn voltage_coil_energy_balance_pd_with_current_loop() {
    let mass = balanced_mass(C0);
    let (k_p, k_d) = pd_gains(mass, 40.0, 0.7);
    let gap0 = 3.2e-3;
    let magnet = json!({
        "name": "m", "body": "car", "rail": "rail", "position": [0.0, 0.0, 0.0],
        "length": 0.1, "law": empm_law(None), "coil": voltage_coil(Some(50.0)),
        "controller": {"type": "pd", "k_p": k_p, "k_d": k_d, "i_bias": 0.0,
                       "reference": hold(C0)},
        "initial_current": k_p * (gap0 - C0)
    });
    let model = Model::from_json(&prismatic_spec(mass, gap0, 0.0, magnet).to_string()).unwrap();
    let dt = 2e-5;
    let out = run(&model, dt, 0.2);
    let n = model.n_state();
    let b = balance(&out, n, dt, EmPm::plain(), prismatic_segment, |row| -row[1]);
    let u_max = out.voltage.iter().fold(0.0_f64, |m, u| m.max(u.abs()));
    println!("  |u| ≤ {u_max:.2} V");
    assert!(u_max < SUPPLY, "no clipping: |u| ≤ {u_max}");
    assert_closes("PD + current loop, 1 segment", &b, 1e-6);
    assert_mechanical_work(&out, n, mass, &b);
}

/// Segment points of a pole face of `length` along body x about the body origin.
fn segment_points(length: f64, n: usize) -> Vec<Vector3<f64>> {
    (0..n)
        .map(|k| Vector3::new(length * (-0.5 + (k as f64 + 0.5) / n as f64), 0.0, 0.0))
        .collect()
}

/// Gap, rate, lateral offset and rate of body points on a free body under the rail
/// `z = 0` (normal +z, lateral axis +y), from a state row `[x, q, ω_b, v_b, …]`.
fn free_body_points(row: &[f64], points: &[Vector3<f64>]) -> Vec<SegmentState> {
    let x = Vector3::new(row[0], row[1], row[2]);
    let q = UnitQuaternion::from_quaternion(Quaternion::new(row[3], row[4], row[5], row[6]));
    let w = Vector3::new(row[7], row[8], row[9]);
    let v = Vector3::new(row[10], row[11], row[12]);
    points
        .iter()
        .map(|p| {
            let r = x + q * p;
            let r_rate = q * (v + w.cross(p));
            SegmentState {
                gap: -r.z,
                gap_rate: -r_rate.z,
                lateral: r.y,
                lateral_rate: r_rate.y,
            }
        })
        .collect()
}

/// A free body carrying one magnet (pole face along x, `n_segments`, sensor at
/// `sensor_x` on the face), held in pitch, roll, yaw and horizontally by a bushing to the
/// ground (vertical free), starting at the reference gap with initial rates.
fn free_body_model(
    n_segments: usize,
    length: f64,
    sensor_x: f64,
    pole_width: Option<f64>,
    v0: [f64; 6],
) -> (Model, f64) {
    let mass = balanced_mass(C0);
    let spec = json!({
        "bodies": [{
            "name": "car", "mass": mass,
            "inertia": [[2.0, 0.0, 0.0], [0.0, 3.0, 0.0], [0.0, 0.0, 4.0]],
            "joint": {"type": "free", "q0": [0.0, 0.0, -C0, 1.0, 0.0, 0.0, 0.0], "v0": v0}
        }],
        "rails": [{"name": "rail"}],
        "markers": [
            {"name": "body", "body": "car"},
            {"name": "ground", "position": [0.0, 0.0, -C0]}
        ],
        "elements": [{
            "type": "bushing", "name": "hold", "marker_i": "body", "marker_j": "ground",
            "stiffness": [1e5, 2e4, 0.0, 1e4, 6e4, 1e4]
        }],
        "magnets": [{
            "name": "m", "body": "car", "rail": "rail", "position": [0.0, 0.0, 0.0],
            "sensor": {"body": "car", "position": [sensor_x, 0.0, 0.0]},
            "length": length, "n_segments": n_segments, "law": empm_law(pole_width),
            "coil": voltage_coil(None), "controller": state_feedback(mass, 60.0)
        }]
    });
    (Model::from_json(&spec.to_string()).unwrap(), mass)
}

#[test]
fn voltage_coil_energy_balance_three_segments_pitching() {
    // A 0.6 m pole face in three segments (centres at x = −0.2, 0, 0.2 m), the sensor
    // over the front segment, the body pitching at about 0.5 rad/s initially.
    let (length, n_seg) = (0.6, 3);
    let (model, _) = free_body_model(n_seg, length, 0.1, None, [0.0, 0.5, 0.0, 0.0, 0.0, 0.0]);
    let dt = 2e-5;
    let out = run(&model, dt, 0.2);
    let n = model.n_state();
    let points = segment_points(length, n_seg);
    let sensor = [Vector3::new(0.1, 0.0, 0.0)];
    let law = EmPm {
        pole_width: None,
        share: 1.0 / n_seg as f64,
    };
    let b = balance(
        &out,
        n,
        dt,
        law,
        |row| free_body_points(row, &points),
        |row| free_body_points(row, &sensor)[0].gap_rate,
    );
    // The segments do move differently: front and rear gap rates differ.
    let spread = out
        .state
        .chunks(n)
        .map(|row| {
            let s = free_body_points(row, &points);
            (s[2].gap_rate - s[0].gap_rate).abs()
        })
        .fold(0.0_f64, f64::max);
    println!("  largest front − rear gap-rate difference {spread:.3e} m/s");
    assert!(spread > 0.05, "pitching: {spread}");
    assert_closes("state feedback, 3 segments, pitching", &b, 1e-6);
    assert!(
        b.sensor_rate_error.abs() > 1e3 * b.residual().abs(),
        "the test sees a back-EMF from the sensor's rate alone"
    );
}

#[test]
fn voltage_coil_energy_balance_lateral_correction() {
    // Pole width 20 mm: guidance and a lateral flux dependence; the body sways laterally
    // (about ±3 mm) and pitches, three segments.
    let (length, n_seg, w) = (0.6, 3, 0.02);
    let (model, _) = free_body_model(n_seg, length, 0.0, Some(w), [0.0, 0.3, 0.0, 0.0, 0.05, 0.0]);
    let dt = 2e-5;
    let out = run(&model, dt, 0.2);
    let n = model.n_state();
    let points = segment_points(length, n_seg);
    let sensor = [Vector3::zeros()];
    let law = EmPm {
        pole_width: Some(w),
        share: 1.0 / n_seg as f64,
    };
    let b = balance(
        &out,
        n,
        dt,
        law,
        |row| free_body_points(row, &points),
        |row| free_body_points(row, &sensor)[0].gap_rate,
    );
    let lateral_max = out.lateral.iter().fold(0.0_f64, |m, y| m.max(y.abs()));
    let guidance_max = out
        .guidance_force
        .iter()
        .fold(0.0_f64, |m, f| m.max(f.abs()));
    println!("  |y| ≤ {lateral_max:.3e} m, |F_y| ≤ {guidance_max:.1} N");
    assert!(lateral_max > 1e-3 && guidance_max > 10.0);
    // The lateral part of the magnet's work alone, to show it matters.
    let lateral_work = simpson(
        dt,
        &out.state
            .chunks(n)
            .zip(&out.current)
            .map(|(row, &i)| {
                free_body_points(row, &points)
                    .iter()
                    .map(|s| law.guidance(i, s.gap, s.lateral) * s.lateral_rate)
                    .sum::<f64>()
            })
            .collect::<Vec<_>>(),
    );
    println!("  guidance work {lateral_work:.3e} J");
    assert!(lateral_work.abs() > 1e3 * b.residual().abs());
    assert_closes("state feedback, 3 segments, lateral", &b, 1e-6);
}

/// The path an error names.
fn named(err: &MaglevError) -> &str {
    match err {
        MaglevError::InvalidParameter { name, .. } => name,
        MaglevError::InvalidModel { element, .. } => element,
        MaglevError::Spec(_) => "<spec>",
    }
}

/// A prismatic single-magnet spec with the given magnet fields merged in.
fn magnet_spec(fields: Value) -> Value {
    let mut magnet = json!({
        "name": "m", "body": "car", "rail": "rail", "position": [0.0, 0.0, 0.0],
        "length": 0.1, "law": empm_law(None)
    });
    for (k, v) in fields.as_object().unwrap() {
        magnet[k] = v.clone();
    }
    prismatic_spec(balanced_mass(C0), C0, 0.0, magnet)
}

fn refused(spec: &Value) -> MaglevError {
    match Model::from_json(&spec.to_string()) {
        Ok(_) => panic!("accepted: {spec}"),
        Err(e) => e,
    }
}

fn pd_controller() -> Value {
    json!({"type": "pd", "k_p": 2400.0, "k_d": 26.0, "i_bias": 0.0, "reference": hold(C0)})
}

/// A small table law spec (4 currents × 4 gaps) of the analytic law, optionally with flux.
fn small_table(with_flux: bool) -> Value {
    let current = [-10.0, -3.0, 3.0, 10.0];
    let gap = [1e-3, 3e-3, 5e-3, 8e-3];
    let (mut lift, mut flux) = (vec![], vec![]);
    for i in current {
        for c in gap {
            lift.push(EmPm::plain().lift(i, c, 0.0));
            flux.push(EmPm::plain().flux(i, c, 0.0));
        }
    }
    let mut t = json!({"type": "table", "current": current, "gap": gap, "lift": lift});
    if with_flux {
        t["flux_linkage"] = json!(flux);
    }
    t
}

#[test]
fn specs_whose_parts_do_not_fit_are_refused_naming_the_item() {
    let voltage = voltage_coil(None);
    let sf = state_feedback(balanced_mass(C0), 60.0);
    let linear_no_flux = json!({"type": "linear", "f0": 700.0, "k_c": 2.6e5, "k_i": 154.0,
                                "c0": C0, "i0": 0.0});
    let driver = json!({"cutoff": 500.0, "current_limit": 10.0});
    let current_coil = json!({"type": "current", "cutoff": 500.0, "current_limit": 10.0});
    let sampled = |sampling: Value| {
        let mut c = pd_controller();
        c["sampling"] = sampling;
        c
    };
    let cases = [
        (
            "voltage coil, linear law without inductance",
            json!({"law": linear_no_flux, "coil": voltage, "controller": sf}),
            "magnets[m].law",
        ),
        (
            "voltage coil, table without flux linkage",
            json!({"law": small_table(false), "coil": voltage, "controller": sf}),
            "magnets[m].law",
        ),
        (
            "PD under a voltage coil without a current loop",
            json!({"coil": voltage, "controller": pd_controller()}),
            "magnets[m].coil.current_loop_gain",
        ),
        (
            "state feedback on a current driver",
            json!({"coil": current_coil, "controller": sf}),
            "magnets[m].controller",
        ),
        (
            "state feedback on the older driver form",
            json!({"driver": driver, "controller": sf}),
            "magnets[m].controller",
        ),
        (
            "supply voltage 0",
            json!({"coil": {"type": "voltage", "resistance": R, "supply_voltage": 0.0}}),
            "magnets[m].coil.supply_voltage",
        ),
        (
            "supply voltage < 0",
            json!({"coil": {"type": "voltage", "resistance": R, "supply_voltage": -48.0}}),
            "magnets[m].coil.supply_voltage",
        ),
        (
            "resistance 0",
            json!({"coil": {"type": "voltage", "resistance": 0.0, "supply_voltage": 48.0}}),
            "magnets[m].coil.resistance",
        ),
        (
            "current-loop gain 0",
            json!({"coil": {"type": "voltage", "resistance": R, "supply_voltage": 48.0,
                            "current_loop_gain": 0.0},
                   "controller": pd_controller()}),
            "magnets[m].coil.current_loop_gain",
        ),
        (
            "sample period 0",
            json!({"coil": current_coil, "controller": sampled(json!({"period": 0.0}))}),
            "magnets[m].controller.sampling.period",
        ),
        (
            "sample period < 0",
            json!({"coil": current_coil, "controller": sampled(json!({"period": -1e-3}))}),
            "magnets[m].controller.sampling.period",
        ),
        (
            "noise std < 0",
            json!({"coil": current_coil,
                   "controller": sampled(json!({"period": 1e-3, "noise_std": -1e-6}))}),
            "magnets[m].controller.sampling.noise_std",
        ),
        (
            "quantum < 0",
            json!({"coil": current_coil,
                   "controller": sampled(json!({"period": 1e-3, "quantum": -1e-6}))}),
            "magnets[m].controller.sampling.quantum",
        ),
        (
            "both driver and coil",
            json!({"driver": driver, "coil": current_coil}),
            "magnets[m].coil",
        ),
        ("neither driver nor coil", json!({}), "magnets[m].coil"),
    ];
    for (what, fields, item) in cases {
        let err = refused(&magnet_spec(fields));
        println!("{what}: {err}");
        assert_eq!(named(&err), item, "{what}: {err}");
    }

    // Tables: a duplicate knot, a hole (a missing value), and NaNs (which JSON cannot
    // carry: set in the parsed spec).
    let coil = json!({"coil": current_coil});
    let mut dup = small_table(false);
    dup["gap"][2] = json!(3e-3);
    let mut hole = small_table(false);
    hole["lift"].as_array_mut().unwrap().pop();
    let with_law = |law: Value| {
        let mut f = coil.clone();
        f["law"] = law;
        magnet_spec(f)
    };
    for (what, spec, item) in [
        ("duplicate gap knot", with_law(dup), "magnets[m].law.gap[2]"),
        ("a hole in the lift", with_law(hole), "magnets[m].law.lift"),
    ] {
        let err = refused(&spec);
        println!("{what}: {err}");
        assert_eq!(named(&err), item, "{what}: {err}");
    }
    type Mutate = fn(&mut TableSpec);
    let nan_cases: [(&str, Mutate, &str); 3] = [
        (
            "NaN lift value",
            |t| t.lift[5] = f64::NAN,
            "magnets[m].law.lift[5]",
        ),
        (
            "NaN current knot",
            |t| t.current[1] = f64::NAN,
            "magnets[m].law.current[1]",
        ),
        (
            "NaN flux linkage",
            |t| t.flux_linkage.as_mut().unwrap()[7] = f64::NAN,
            "magnets[m].law.flux_linkage[7]",
        ),
    ];
    for (what, mutate, item) in nan_cases {
        let mut spec: ModelSpec = serde_json::from_value(with_law(small_table(true))).unwrap();
        match &mut spec.magnets[0].law {
            ForceLawSpec::Table(t) => mutate(t),
            _ => unreachable!(),
        }
        let err = Model::from_spec(&spec).expect_err(what);
        println!("{what}: {err}");
        assert_eq!(named(&err), item, "{what}: {err}");
    }
}

#[test]
fn state_layout_names_and_kinds_of_the_chain_parts() {
    // Magnet `a`: voltage coil under a delayed sampled state feedback; magnet `b`: a
    // current driver under a continuous PD; the body on a prismatic joint.
    let mut sf = state_feedback(balanced_mass(C0), 60.0);
    sf["sampling"] = json!({"period": 1e-3, "delay": true});
    let magnet = |name: &str, x: f64| {
        json!({"name": name, "body": "car", "rail": "rail", "position": [x, 0.0, 0.0],
               "length": 0.1, "law": empm_law(None)})
    };
    let mut a = magnet("a", -0.2);
    a["coil"] = voltage_coil(None);
    a["controller"] = sf;
    a["initial_current"] = json!(1.5);
    let mut b = magnet("b", 0.2);
    b["coil"] = json!({"type": "current", "cutoff": 500.0, "current_limit": 10.0});
    b["controller"] = pd_controller();
    b["initial_current"] = json!(-0.5);
    let mut spec = prismatic_spec(2.0 * balanced_mass(C0), C0, 0.0, a);
    spec["magnets"].as_array_mut().unwrap().push(b);
    let model = Model::from_json(&spec.to_string()).unwrap();
    let layout = &model.layout;
    let expected = [
        ("car.s", StateKind::Length),
        ("car.s_rate", StateKind::Velocity),
        ("a.current", StateKind::Current),
        ("a.held_command", StateKind::Held),
        ("a.pending_command", StateKind::Held),
        ("b.current", StateKind::Current),
    ];
    let got: Vec<(&str, StateKind)> = layout
        .names
        .iter()
        .map(String::as_str)
        .zip(layout.kinds.iter().copied())
        .collect();
    assert_eq!(got, expected);
    assert_eq!((layout.nq, layout.nv, layout.nx), (1, 1, 4));
    assert_eq!(
        layout.kinds.iter().map(|k| k.as_str()).collect::<Vec<_>>(),
        ["length", "velocity", "current", "held", "held", "current"]
    );
    let y0 = model.initial_state();
    assert_eq!(&y0[2..], &[1.5, 0.0, 0.0, -0.5]);
    assert_eq!(
        (
            model.magnets[0].coil_offset,
            model.magnets[0].controller_offset
        ),
        (2, 3)
    );
    assert_eq!(
        (
            model.magnets[1].coil_offset,
            model.magnets[1].controller_offset
        ),
        (5, 6)
    );
    assert_eq!(model.sample_periods(), &[1e-3]);
    // Held states have no rate; the coil currents do.
    let mut ws = model.workspace();
    let mut rate = vec![f64::NAN; model.n_state()];
    let mut y = y0.to_vec();
    y[0] = -3.2e-3;
    model.derivative_into(0.0, &y, &mut rate, &mut ws);
    assert_eq!(&rate[3..5], &[0.0, 0.0]);
    assert!(rate[2] != 0.0 && rate[5] != 0.0);
    // A sample shifts the pending command into the held one and computes a fresh one.
    y[4] = 7.0;
    model.sample_inplace(1e-3, &mut y, &mut ws);
    assert_eq!(y[3], 7.0);
    let (k_gap, k_gap_rate, k_current) = state_feedback_gains(balanced_mass(C0), R, 60.0);
    let fresh = -k_gap * (3.2e-3 - C0) - k_gap_rate * 0.0 - k_current * 1.5;
    assert!(
        (y[4] - fresh).abs() < 1e-12 * fresh.abs(),
        "{} vs {fresh}",
        y[4]
    );
    // Not a sample instant: nothing changes.
    let before = y.clone();
    model.sample_inplace(1.5e-3, &mut y, &mut ws);
    assert_eq!(y, before);
}

#[test]
fn voltage_coil_energy_balance_with_the_supply_clipping() {
    // An 8 V supply clips the state feedback's command for the first few milliseconds:
    // the applied voltage is what enters the balance, which still closes (the kinks of
    // the clipped voltage cost a little quadrature accuracy).
    let mass = balanced_mass(C0);
    let magnet = json!({
        "name": "m", "body": "car", "rail": "rail", "position": [0.0, 0.0, 0.0],
        "length": 0.1, "law": empm_law(None),
        "coil": {"type": "voltage", "resistance": R, "supply_voltage": 8.0},
        "controller": state_feedback(mass, 60.0)
    });
    let model = Model::from_json(&prismatic_spec(mass, 3.3e-3, 0.0, magnet).to_string()).unwrap();
    let dt = 2e-5;
    let out = run(&model, dt, 0.2);
    let n = model.n_state();
    let clipped = out.voltage.iter().filter(|u| u.abs() == 8.0).count();
    let commanded = out.current_ref.iter().fold(0.0_f64, |m, u| m.max(u.abs()));
    println!("  {clipped} samples clipped at the 8 V supply (command up to {commanded:.2} V)");
    assert!(clipped > 10, "{clipped}");
    let b = balance(&out, n, dt, EmPm::plain(), prismatic_segment, |row| -row[1]);
    assert_closes("state feedback, clipped at the supply", &b, 1e-6);
    assert_mechanical_work(&out, n, mass, &b);
}

#[test]
fn voltage_coil_current_limit_holds_the_current() {
    // `VoltageCoil::current_limit`: "at |i| >= limit the chopper applies no more voltage
    // that would drive |i| further than the resistive drop R i (the current holds)". A
    // body falling away from the rail (gap rate > 0) induces a negative back-EMF that
    // raises the current while the chopper applies R i.
    let mass = balanced_mass(C0);
    let limit = 0.4;
    let magnet = json!({
        "name": "m", "body": "car", "rail": "rail", "position": [0.0, 0.0, 0.0],
        "length": 0.1, "law": empm_law(None),
        "coil": {"type": "voltage", "resistance": R, "supply_voltage": 48.0,
                 "current_limit": limit},
        "controller": state_feedback(mass, 60.0)
    });
    let model = Model::from_json(&prismatic_spec(mass, 3.3e-3, 0.0, magnet).to_string()).unwrap();
    let out = run(&model, 2e-5, 0.1);
    let i_max = out.current.iter().fold(0.0_f64, |m, &i| m.max(i));
    println!("current limit {limit} A: largest current {i_max:.4} A");
    // Within what one step past the limit adds (the hold switches on at a state).
    assert!(
        i_max <= limit * (1.0 + 1e-3),
        "{i_max} A past the {limit} A limit"
    );
}

#[test]
fn voltage_coil_energy_balance_linear_law() {
    // The linear law is conservative too: W′ = ½ L0 δi² − k_i δi δc + ½ k_c δc² − f0 δc
    // gives ψ = ∂W′/∂i = L0 δi − k_i δc and F = −∂W′/∂c = f0 − k_c δc + k_i δi.
    let mass = balanced_mass(C0);
    let (k_c, k_i, l0) = linearisation();
    let f0 = force(0.0, C0);
    let law = json!({"type": "linear", "f0": f0, "k_c": k_c, "k_i": k_i, "c0": C0,
                     "i0": 0.0, "inductance": l0});
    let magnet = json!({
        "name": "m", "body": "car", "rail": "rail", "position": [0.0, 0.0, 0.0],
        "length": 0.1, "law": law, "coil": voltage_coil(None),
        "controller": state_feedback(mass, 60.0)
    });
    let model = Model::from_json(&prismatic_spec(mass, 3.3e-3, 0.0, magnet).to_string()).unwrap();
    let dt = 2e-5;
    let out = run(&model, dt, 0.2);
    let n = model.n_state();
    let (mut p_in, mut p_r, mut p_mech) = (vec![], vec![], vec![]);
    let energy = |i: f64, c: f64| {
        let dc = c - C0;
        let psi = l0 * i - k_i * dc;
        let coenergy = 0.5 * l0 * i * i - k_i * i * dc + 0.5 * k_c * dc * dc - f0 * dc;
        i * psi - coenergy
    };
    for (k, row) in out.state.chunks(n).enumerate() {
        let (u, i, c, c_rate) = (out.voltage[k], out.current[k], -row[0], -row[1]);
        p_in.push(u * i);
        p_r.push(R * i * i);
        p_mech.push(-(f0 - k_c * (c - C0) + k_i * i) * c_rate);
    }
    let last = out.t.len() - 1;
    let c_at = |k: usize| -out.state[k * n];
    let b = Balance {
        input: simpson(dt, &p_in),
        resistive: simpson(dt, &p_r),
        stored: energy(out.current[last], c_at(last)) - energy(out.current[0], c_at(0)),
        mechanical: simpson(dt, &p_mech),
        pm_term: 0.0,
        sensor_rate_error: 0.0,
    };
    assert_closes("linear law, state feedback", &b, 1e-6);
    assert_mechanical_work(&out, n, mass, &b);
}
