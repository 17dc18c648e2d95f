//! How runs end and what the core measures while they run, against closed forms: a body
//! too heavy for its magnet rests on its stop pressed in by its static deflection, a free
//! fall leaves the rail's reach when ballistics say, RK4's step bound of a mass on a stop
//! follows from its eigenvalues, an interrupt stops a run at the next poll, and both
//! integrators end on `t_end`.

mod support;

use _maglev::simulate::{simulate_with, RunStatus, GAP_BOUND, INTERRUPT_STRIDE};
use _maglev::{simulate, IntegrationParameters, MaglevError, Method, Model};
use serde_json::{json, Value};
use support::*;

const LANDING_GAP: f64 = 5e-3;
const STOP_STIFFNESS: f64 = 2e6;
const STOP_DAMPING: f64 = 2e3;
const CURRENT_LIMIT: f64 = 10.0;

fn params(dt: f64, t_end: f64) -> IntegrationParameters {
    IntegrationParameters {
        dt,
        t_end,
        output_dt: dt,
        ..Default::default()
    }
}

/// A body of `mass` under a flat rail starting at `gap0`, with a landing stop and, if
/// `controlled`, a PD-controlled magnet switched on at 0.1 s holding 3 mm.
fn spec(mass: f64, gap0: f64, controlled: bool) -> Value {
    let (k_p, k_d) = pd_gains(balanced_mass(C0), 60.0, 0.7);
    let mut magnet = json!({
        "name": "m", "body": "car", "rail": "rail", "position": [0.0, 0.0, 0.0],
        "length": 0.1, "law": empm_law(None),
        "coil": {"type": "current", "cutoff": 500.0, "current_limit": CURRENT_LIMIT},
    });
    if controlled {
        magnet["controller"] = json!({"type": "pd", "k_p": k_p, "k_d": k_d, "i_bias": 0.0,
                                      "reference": hold(C0), "on_time": 0.1});
    }
    let mut s = prismatic_spec(mass, gap0, 0.0, magnet);
    s["stops"] = json!([{"name": "skid", "body": "car", "rail": "rail",
                         "position": [0.0, 0.0, 0.0], "landing_gap": LANDING_GAP,
                         "stiffness": STOP_STIFFNESS, "damping": STOP_DAMPING}]);
    s
}

fn model(spec: &Value) -> Model {
    Model::from_json(&spec.to_string()).unwrap()
}

#[test]
fn a_body_too_heavy_for_its_magnet_rests_pressed_into_its_stop() {
    let mass = 20.0 * balanced_mass(C0);
    let mut s = spec(mass, LANDING_GAP, true);
    // Damped near critically, so that it settles within the run.
    s["stops"][0]["damping"] = json!(2.0 * (STOP_STIFFNESS * mass).sqrt());
    let m = model(&s);
    let out = simulate(&m, &params(1e-4, 2.0), None).unwrap();
    assert!(out.status.completed(), "{:?}", out.status);
    let d = &out.diagnostics;
    // The static balance k δ = m g − F(i_limit, c_land + δ), solved by fixed point.
    let mut depth = 0.0;
    for _ in 0..200 {
        depth = (mass * G - force(CURRENT_LIMIT, LANDING_GAP + depth)) / STOP_STIFFNESS;
    }
    assert!(depth > 0.0);
    let final_depth = out.gap.last().unwrap() - LANDING_GAP;
    assert!(
        (final_depth - depth).abs() < 1e-3 * depth,
        "{final_depth} vs {depth}"
    );
    // Dropped from the skid's edge it overshoots, by at most the undamped drop's 2×.
    let deepest = d.max_penetration[0];
    assert!(
        deepest >= final_depth && deepest < 2.0 * depth,
        "{deepest} vs {depth}"
    );
    // On from 0.1 s to the end; at the limit and landed all that time.
    assert!(
        (d.control_on_time[0] - 1.9).abs() < 2e-4,
        "{:?}",
        d.control_on_time
    );
    assert!(
        (d.saturated_time[0] - 1.9).abs() < 0.01,
        "{:?}",
        d.saturated_time
    );
    assert!((d.longest_saturation[0] - d.saturated_time[0]).abs() < 1e-9);
    assert!(d.never_lifted[0]);
    assert_eq!(d.landed_time[0], d.control_on_time[0]);
    assert_eq!(d.stop_travel[0], f64::INFINITY);
}

#[test]
fn a_magnet_that_lifts_off_is_not_reported_stuck() {
    let m = model(&spec(balanced_mass(C0), LANDING_GAP, true));
    let out = simulate(&m, &params(1e-4, 1.0), None).unwrap();
    let d = &out.diagnostics;
    assert!(out.status.completed());
    assert!(!d.never_lifted[0]);
    assert!(d.landed_time[0] < 0.1 * d.control_on_time[0], "{d:?}");
    // Set down at the skid's edge it touches down at once, then lifts off.
    assert_eq!(d.contact_changes[0], 2, "{:?}", out.events);
    assert!(d.saturated_time[0] < 0.05, "{d:?}");
}

#[test]
fn a_free_fall_leaves_the_rails_reach_when_ballistics_say() {
    // No controller, no stop reached, twice the mass the permanent magnet carries: the body
    // falls; once the magnet's pull is negligible the fall is ballistic.
    let mut s = spec(4.0 * balanced_mass(C0), C0, false);
    s["stops"] = json!([]);
    let m = model(&s);
    let out = simulate(&m, &params(1e-4, 5.0), None).unwrap();
    let status: &RunStatus = &out.status;
    assert_eq!(status.kind(), "unstable", "{status:?}");
    assert_eq!(status.element, "m");
    assert!(status.message.contains("reach"), "{}", status.message);
    // Without any magnet pull the fall from C0 would take sqrt(2 (1 − C0) / g); the pull
    // only delays it, by less than the time to fall the first few millimetres.
    let ballistic = (2.0 * (GAP_BOUND - C0) / G).sqrt();
    assert!(
        status.time >= ballistic - 1e-3,
        "{} vs {ballistic}",
        status.time
    );
    assert!(
        status.time < ballistic + 0.05,
        "{} vs {ballistic}",
        status.time
    );
    assert!(out.t.last().unwrap() <= &status.time);
    assert!(out.state.iter().all(|v| v.is_finite()));
}

/// RK4's amplification at `z`, written out independently of the core.
fn rk4_gain(re: f64, im: f64, h: f64) -> f64 {
    let (zr, zi) = (re * h, im * h);
    let mut pr = 1.0;
    let mut pi = 0.0;
    let (mut tr, mut ti) = (1.0, 0.0);
    for k in 1..=4 {
        let (nr, ni) = (tr * zr - ti * zi, tr * zi + ti * zr);
        tr = nr / k as f64;
        ti = ni / k as f64;
        pr += tr;
        pi += ti;
    }
    (pr * pr + pi * pi).sqrt()
}

#[test]
fn the_rk4_step_bound_of_a_mass_on_a_stop_follows_from_its_eigenvalues() {
    // A light body resting on its skid under gravity alone (no magnet):
    // m ẍ = −k x − d ẋ about the rest point.
    let mass = 2.0;
    let mut s = spec(mass, LANDING_GAP, false);
    s["magnets"] = json!([]);
    let depth = mass * G / STOP_STIFFNESS;
    s["bodies"][0]["joint"]["q0"] = json!([-(LANDING_GAP + depth)]);
    let m = model(&s);
    let k = STOP_STIFFNESS;
    let disc = STOP_DAMPING * STOP_DAMPING - 4.0 * k * mass;
    assert!(disc < 0.0);
    let (re, im) = (-STOP_DAMPING / (2.0 * mass), (-disc).sqrt() / (2.0 * mass));
    let y0 = m.initial_state().to_vec();
    let bound = _maglev::simulate::stability::rk4_step_bound(&m, &y0, 1.0).unwrap();
    let rel = ((bound.fastest.re - re).powi(2) + (bound.fastest.im.abs() - im).powi(2)).sqrt()
        / (re * re + im * im).sqrt();
    assert!(rel < 1e-5, "{:?} vs {re} ± {im}i", bound.fastest);
    // The bound by bisection on the written-out gain.
    let (mut lo, mut hi) = (0.0, 10.0 / (re * re + im * im).sqrt());
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if rk4_gain(re, im, mid) <= 1.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    assert!(
        (bound.dt_max - lo).abs() < 1e-4 * lo,
        "{} vs {lo}",
        bound.dt_max
    );
    let run = |dt: f64| simulate(&m, &params(dt, 0.2), None);
    match run(1.05 * lo) {
        Err(MaglevError::InvalidParameter { name, allowed, .. }) => {
            assert_eq!(name, "dt");
            assert!(allowed.contains("RK4 is unstable"), "{allowed}");
        }
        other => panic!("expected the step to be refused, got {other:?}"),
    }
    assert!(run(0.95 * lo).unwrap().status.completed());
    let unchecked = IntegrationParameters {
        check_step: false,
        ..params(1.05 * lo, 0.2)
    };
    assert!(simulate(&m, &unchecked, None).is_ok());
}

#[test]
fn an_interrupt_stops_the_run_at_the_next_poll() {
    let m = model(&spec(balanced_mass(C0), LANDING_GAP, true));
    for method in [Method::Rk4, Method::Dopri5] {
        let mut polls = 0;
        let mut interrupt = || {
            polls += 1;
            polls >= 2
        };
        let p = IntegrationParameters {
            method,
            max_step: 1e-4,
            ..params(1e-4, 10.0)
        };
        let out = simulate_with(&m, &p, None, &mut interrupt).unwrap();
        assert_eq!(out.status.kind(), "interrupted", "{method:?}");
        assert_eq!(out.n_steps, 2 * INTERRUPT_STRIDE, "{method:?}");
        assert!(out.status.time < 10.0);
        assert!((out.t.last().unwrap() - out.status.time).abs() < 1e-12);
    }
}

#[test]
fn both_integrators_end_on_t_end_off_the_output_grid() {
    let m = model(&spec(balanced_mass(C0), LANDING_GAP, true));
    for method in [Method::Rk4, Method::Dopri5] {
        let p = IntegrationParameters {
            method,
            dt: 1e-4,
            t_end: 0.0105,
            output_dt: 1e-3,
            ..Default::default()
        };
        let out = simulate(&m, &p, None).unwrap();
        assert_eq!(out.t.len(), 12, "{method:?}: {:?}", out.t);
        assert_eq!(*out.t.last().unwrap(), 0.0105, "{method:?}");
        assert!(out.status.completed());
        assert_eq!(out.status.time, 0.0105);
    }
}

#[test]
fn runs_that_cannot_be_done_are_refused_with_what_they_need() {
    let m = model(&spec(balanced_mass(C0), LANDING_GAP, true));
    let e = simulate(&m, &params(1e-6, 1e4), None)
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("t_end = ") && e.contains("GiB"), "{e}");
    let p = IntegrationParameters {
        output_dt: 1.0,
        ..params(1e-6, 1e4)
    };
    let e = simulate(&m, &p, None).unwrap_err().to_string();
    assert!(e.starts_with("dt = ") && e.contains("max_steps"), "{e}");
}

#[test]
fn a_non_finite_number_in_a_spec_is_named_by_its_field() {
    let s = spec(1.0, C0, false)
        .to_string()
        .replace("\"mass\":1.0", "\"mass\":NaN");
    assert!(s.contains("NaN"), "{s}");
    let e = Model::from_json(&s).unwrap_err().to_string();
    assert!(e.contains("field \"mass\" is not finite (got NaN)"), "{e}");
    let mut big = spec(1.0, C0, false);
    big["magnets"][0]["n_segments"] = json!(1_000_000_000_000u64);
    let e = Model::from_json(&big.to_string()).unwrap_err().to_string();
    assert!(
        e.starts_with("magnets[m].n_segments = 1000000000000: must be an integer in [1, 1000]"),
        "{e}"
    );
}

#[test]
fn a_section_shorter_than_a_micrometre_is_refused_not_looped_over() {
    use _maglev::guideway::alignment::{Alignment, Section};
    let e = Alignment::new(
        vec![Section::Clothoid {
            length: 5e-324,
            curvature_start: 0.0,
            curvature_end: 0.01,
            cant_start: 0.0,
            cant_end: 0.0,
        }],
        (0.0, 0.0),
        0.0,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.starts_with("sections[0].length = 5e-324: must be finite and >= 1e-6 m"),
        "{e}"
    );
}
