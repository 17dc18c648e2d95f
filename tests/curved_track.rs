//! The curved guideway inside the time loop: gaps against rails that follow a canted arc
//! (closed form on the circle), gap rates on a clothoid with a cant ramp and profiles
//! (finite differences), the track frame's prescribed motion (finite differences of the
//! alignment, and the closed-form relative acceleration of a free body), events and errors.

use _maglev::{simulate, IntegrationParameters, Model};
use nalgebra::{UnitQuaternion, Vector3};
use serde_json::{json, Value};

const K: f64 = 2.4639e-4;
const I_PM: f64 = 9.1;
const C_PM: f64 = 2.4e-3;

fn magnet(name: &str, rail: &str, position: [f64; 3]) -> Value {
    json!({
        "name": name, "body": "car", "rail": rail, "position": position,
        "length": 0.15, "n_segments": 3,
        "law": {"type": "empm", "k": K, "i_pm": I_PM, "c_pm": C_PM},
        "driver": {"cutoff": 500.0, "current_limit": 10.0}, "initial_current": 1.0
    })
}

fn track_body(s0: f64, speed: f64, acceleration: f64) -> Value {
    json!({"name": "track", "joint": {"type": "track", "s0": s0, "speed": speed,
                                      "acceleration": acceleration}})
}

fn car(parent: Option<&str>, q0: [f64; 7], v0: [f64; 6], inertia: [f64; 3]) -> Value {
    json!({"name": "car", "mass": 280.0,
           "inertia": [[inertia[0], 0.0, 0.0], [0.0, inertia[1], 0.0], [0.0, 0.0, inertia[2]]],
           "joint": {"type": "free", "parent": parent, "q0": q0, "v0": v0}})
}

fn quaternion(roll: f64, pitch: f64, yaw: f64) -> [f64; 4] {
    let c = UnitQuaternion::from_euler_angles(roll, pitch, yaw).coords;
    [c[3], c[0], c[1], c[2]]
}

/// The rails of the tests: a lift face above, a lateral face, an oblique face.
fn rails() -> Value {
    json!([
        {"name": "up", "track": {"lateral": 0.25, "height": 0.05, "roll": 0.0}},
        {"name": "side", "track": {"lateral": -0.65, "height": -0.1,
                                   "roll": std::f64::consts::FRAC_PI_2}},
        {"name": "oblique", "track": {"lateral": 0.4, "height": 0.2, "roll": 0.4}}
    ])
}

/// Magnet centres on the car spread ±1.5 m along it, one per rail and position.
fn magnets() -> Vec<Value> {
    let mut out = Vec::new();
    for (k, x) in [-1.5, 0.0, 1.5].into_iter().enumerate() {
        out.push(magnet(&format!("up{k}"), "up", [x, 0.25, 0.047]));
        out.push(magnet(&format!("side{k}"), "side", [x, -0.55, -0.1]));
        out.push(magnet(&format!("oblique{k}"), "oblique", [x, 0.39, 0.18]));
    }
    out
}

const RADIUS: f64 = 30.0;
const CANT: f64 = -0.08;

fn arc_model(under_track: bool) -> Model {
    let pose = [0.3, 0.02, -0.01];
    let q = quaternion(0.002, -0.003, 0.002);
    let (bodies, q0) = if under_track {
        (
            vec![track_body(20.0, 0.0, 0.0)],
            [pose[0], pose[1], pose[2], q[0], q[1], q[2], q[3]],
        )
    } else {
        // The same pose in world coordinates: the track frame at s = 20 m composed with it.
        let phi = 20.0 / RADIUS;
        let frame = UnitQuaternion::from_euler_angles(CANT, 0.0, phi);
        let origin = Vector3::new(RADIUS * phi.sin(), RADIUS * (1.0 - phi.cos()), 0.0);
        let p = origin + frame * Vector3::from(pose);
        let rel = UnitQuaternion::from_euler_angles(0.002, -0.003, 0.002);
        let c = (frame * rel).coords;
        (vec![], [p.x, p.y, p.z, c[3], c[0], c[1], c[2]])
    };
    let mut bodies = bodies;
    bodies.push(car(
        under_track.then_some("track"),
        q0,
        [0.0; 6],
        [25.0, 36.0, 57.0],
    ));
    let spec = json!({
        "gravity": [0.0, 0.0, 0.0],
        "guideway": {"sections": [{"type": "arc", "length": 60.0,
                                   "curvature": 1.0 / RADIUS, "cant": CANT}]},
        "bodies": bodies, "rails": rails(), "magnets": magnets()
    });
    Model::from_json(&spec.to_string()).unwrap()
}

/// Gap of world point `r` against a rail `(d, h, θ)` of the canted left arc from the
/// origin (heading +x, centre (0, R)), by hand: the cross-section is the vertical plane
/// through the centre; `ℓ` is the offset towards the centre, `z` the height.
fn arc_gap(r: &Vector3<f64>, d: f64, h: f64, roll: f64) -> f64 {
    let ell = RADIUS - (r.x * r.x + (RADIUS - r.y).powi(2)).sqrt();
    let (sf, cf) = CANT.sin_cos();
    let rho_y = ell * cf + r.z * sf;
    let rho_z = -ell * sf + r.z * cf;
    -roll.sin() * (d - rho_y) + roll.cos() * (h - rho_z)
}

#[test]
fn gaps_on_a_canted_arc_match_the_circle() {
    for under_track in [true, false] {
        let model = arc_model(under_track);
        let mut ws = model.workspace();
        let y = model.initial_state().to_vec();
        let mut rate = vec![0.0; y.len()];
        model.derivative_into(0.0, &y, &mut rate, &mut ws);
        let car = model
            .tree
            .bodies
            .iter()
            .position(|b| b.name == "car")
            .unwrap();
        let placements = [
            ("up", 0.25, 0.05, 0.0),
            ("side", -0.65, -0.1, std::f64::consts::FRAC_PI_2),
            ("oblique", 0.4, 0.2, 0.4),
        ];
        let mut worst: f64 = 0.0;
        for (m, out) in model.magnets.iter().zip(&ws.magnets) {
            let (_, d, h, roll) = placements
                .iter()
                .find(|p| m.name.starts_with(p.0))
                .copied()
                .unwrap();
            let r = ws.bodies[car].point_position(&m.sensor_point);
            let expected = arc_gap(&r, d, h, roll);
            worst = worst.max((out.gap - expected).abs());
            assert!(out.on_rail, "{}", m.name);
            // A body at rest on a fixed rail: no rate.
            assert!(out.gap_rate.abs() < 1e-15, "{}: {}", m.name, out.gap_rate);
        }
        eprintln!("arc gaps, under_track = {under_track}: worst {worst:e} m");
        assert!(
            worst < 1e-12,
            "under_track = {under_track}: worst {worst:e} m"
        );
        // The gaps are those placed: millimetres above, about 0.1 m at the side.
        assert!(ws.magnets.iter().all(|m| m.gap > 0.0 && m.gap < 0.15));
    }
}

/// A tangent, a clothoid with a cant ramp and an arc, with sinusoidal vertical and
/// lateral profiles on every rail.
fn clothoid_spec(s0: f64, speed: f64, acceleration: f64, v0: [f64; 6]) -> Value {
    let spacing = 0.05;
    let values = |amplitude: f64, wavelength: f64| -> Vec<f64> {
        (0..=1600)
            .map(|k| {
                amplitude * (2.0 * std::f64::consts::PI * k as f64 * spacing / wavelength).sin()
            })
            .collect()
    };
    let mut rails = rails();
    for (k, rail) in rails.as_array_mut().unwrap().iter_mut().enumerate() {
        rail["vertical_profile"] =
            json!({"s0": 0.0, "spacing": spacing, "values": values(1e-3, 3.0 + k as f64)});
        rail["lateral_profile"] =
            json!({"s0": 0.0, "spacing": spacing, "values": values(2e-3, 4.5 + k as f64)});
    }
    let q = quaternion(0.002, -0.003, 0.002);
    json!({
        "gravity": [0.0, 0.0, -9.80665],
        "guideway": {"start_position": [5.0, -2.0], "start_heading": 0.3, "sections": [
            {"type": "tangent", "length": 10.0},
            {"type": "clothoid", "length": 30.0, "curvature_start": 0.0,
             "curvature_end": -1.0 / 40.0, "cant_start": 0.0, "cant_end": 0.1},
            {"type": "arc", "length": 40.0, "curvature": -1.0 / 40.0, "cant": 0.1}
        ]},
        "bodies": [track_body(s0, speed, acceleration),
                   car(Some("track"), [0.1, 0.01, -0.02, q[0], q[1], q[2], q[3]], v0,
                       [25.0, 36.0, 57.0])],
        "rails": rails, "magnets": magnets()
    })
}

#[test]
fn gap_rates_on_a_clothoid_with_cant_ramp_and_profiles_match_finite_differences() {
    let v0 = [0.02, -0.03, 0.05, 0.4, -0.2, 0.03];
    let model = Model::from_json(&clothoid_spec(22.0, 3.0, 0.5, v0).to_string()).unwrap();
    let mut ws = model.workspace();
    let y = model.initial_state().to_vec();
    let n = y.len();
    let t = 0.3;
    let mut rate = vec![0.0; n];
    model.derivative_into(t, &y, &mut rate, &mut ws);
    let rates: Vec<f64> = ws.magnets.iter().map(|m| m.gap_rate).collect();
    let eps = 1e-6;
    let gaps_at = |sign: f64| -> Vec<f64> {
        let mut w = model.workspace();
        let shifted: Vec<f64> = y
            .iter()
            .zip(&rate)
            .map(|(a, b)| a + sign * eps * b)
            .collect();
        let mut r = vec![0.0; n];
        model.derivative_into(t + sign * eps, &shifted, &mut r, &mut w);
        w.magnets.iter().map(|m| m.gap).collect()
    };
    let (plus, minus) = (gaps_at(1.0), gaps_at(-1.0));
    let mut worst: f64 = 0.0;
    for k in 0..rates.len() {
        let fd = (plus[k] - minus[k]) / (2.0 * eps);
        worst = worst.max((fd - rates[k]).abs());
        // Every rate is well away from zero, so the comparison means something.
        assert!(
            rates[k].abs() > 1e-3,
            "{}: {}",
            model.magnets[k].name,
            rates[k]
        );
    }
    eprintln!("clothoid gap rates: worst FD difference {worst:e} m/s");
    assert!(worst < 2e-8, "worst gap-rate error {worst:e} m/s");
}

/// A body welded to the track frame at an offset.
fn welded_model(s0: f64, speed: f64, acceleration: f64) -> Model {
    let spec = json!({
        "gravity": [0.0, 0.0, 0.0],
        "guideway": {"start_heading": -0.4, "sections": [
            {"type": "clothoid", "length": 30.0, "curvature_start": 0.01,
             "curvature_end": 0.05, "cant_start": -0.02, "cant_end": -0.12}
        ]},
        "bodies": [track_body(s0, speed, acceleration),
                   {"name": "seat", "mass": 10.0,
                    "inertia": [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
                    "joint": {"type": "fixed", "parent": "track",
                              "position": [0.2, 0.4, 0.6]}}]
    });
    Model::from_json(&spec.to_string()).unwrap()
}

#[test]
fn the_track_frame_moves_with_the_alignment() {
    let model = welded_model(4.0, 5.0, 1.5);
    let t = 1.1;
    let eps = 1e-5;
    let state = |time: f64| {
        let mut ws = model.workspace();
        let y = model.initial_state().to_vec();
        let mut rate = vec![0.0; y.len()];
        model.derivative_into(time, &y, &mut rate, &mut ws);
        let seat = &ws.bodies[1];
        (
            seat.origin(),
            seat.rotation(),
            seat.point_velocity(&Vector3::zeros()),
            seat.rotation() * seat.velocity.fixed_rows::<3>(0).into_owned(),
            seat.origin_acceleration_world(),
        )
    };
    let (_, rot, v, w, a) = state(t);
    let (p1, r1, v1, _, _) = state(t + eps);
    let (p0, r0, v0, _, _) = state(t - eps);
    let v_fd = (p1 - p0) / (2.0 * eps);
    let a_fd = (v1 - v0) / (2.0 * eps);
    // ω from the rotation's rate: [ω]× = Ṙ Rᵀ.
    let skew = (r1 - r0) / (2.0 * eps) * rot.transpose();
    let w_fd = Vector3::new(skew[(2, 1)], skew[(0, 2)], skew[(1, 0)]);
    assert!((v - v_fd).norm() < 1e-8, "{v} vs {v_fd}");
    assert!((w - w_fd).norm() < 1e-8, "{w} vs {w_fd}");
    assert!((a - a_fd).norm() < 1e-6, "{a} vs {a_fd}");
    assert!(a.norm() > 0.5, "the offset point accelerates: {a}");
}

#[test]
fn a_free_body_at_relative_rest_falls_at_the_closed_form_relative_acceleration() {
    // Relative to a frame moving with ṡ, s̈ along a clothoid with cant ramp, a body at its
    // origin and at relative rest, under gravity only, has the relative acceleration
    // g − a_O (linear) and −ω̇_frame (angular, isotropic inertia: no gyroscopic moment), in
    // the frame's axes.
    let (s0, speed, accel) = (12.0, 4.0, -0.8);
    let t = 0.7;
    let mut spec = clothoid_spec(s0, speed, accel, [0.0; 6]);
    spec["bodies"][1] = car(
        Some("track"),
        [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
        [0.0; 6],
        [30.0, 30.0, 30.0],
    );
    spec["magnets"] = json!([]);
    spec["rails"] = json!([]);
    let model = Model::from_json(&spec.to_string()).unwrap();
    let mut ws = model.workspace();
    // At relative rest at time t: the car's (absolute) velocity coordinates are the frame's.
    let mut y = model.initial_state().to_vec();
    let (nq, nv) = (model.layout.nq, model.layout.nv);
    let (q, v) = y.split_at_mut(nq);
    v[..nv].fill(0.0);
    model.tree.absolute_velocities_inplace(t, q, &mut v[..nv]);
    let mut rate = vec![0.0; y.len()];
    model.derivative_into(t, &y, &mut rate, &mut ws);

    let s = s0 + speed * t + 0.5 * accel * t * t;
    let s_rate = speed + accel * t;
    // On the clothoid (10 m ≤ s ≤ 40 m): κ = κ'(s − 10), φ = φ'(s − 10).
    let (kappa_rate, cant_rate) = (-1.0 / 40.0 / 30.0, 0.1 / 30.0);
    let (kappa, cant) = (kappa_rate * (s - 10.0), cant_rate * (s - 10.0));
    let (sf, cf) = cant.sin_cos();
    let g = 9.80665;
    let linear = Vector3::new(
        -accel,
        -g * sf - s_rate * s_rate * kappa * cf,
        -g * cf + s_rate * s_rate * kappa * sf,
    );
    let turn = Vector3::new(cant_rate, kappa * sf, kappa * cf);
    let turn_rate = Vector3::new(
        0.0,
        kappa_rate * sf + kappa * cant_rate * cf,
        kappa_rate * cf - kappa * cant_rate * sf,
    );
    let angular = -(turn * accel + turn_rate * s_rate * s_rate);
    // The car's velocity coordinates are absolute: its own spatial acceleration. Relative
    // to the frame, subtract the frame's spatial acceleration (same axes and origin here).
    let qdd = &ws.qdd;
    let frame = ws.bodies[0].bias;
    let got_angular = Vector3::new(qdd[0] - frame[0], qdd[1] - frame[1], qdd[2] - frame[2]);
    let got_linear = Vector3::new(qdd[3] - frame[3], qdd[4] - frame[4], qdd[5] - frame[5]);
    assert!(
        (got_linear - linear).norm() < 1e-12,
        "{got_linear} vs {linear}"
    );
    assert!(
        (got_angular - angular).norm() < 1e-14,
        "{got_angular} vs {angular}"
    );
    // Absolutely, a torque-free isotropic body keeps its angular velocity.
    assert!(Vector3::new(qdd[0], qdd[1], qdd[2]).norm() < 1e-15);
}

#[test]
fn the_world_motion_stays_continuous_where_the_frame_rotation_rate_steps() {
    // At the tangent → clothoid joint (s = 10 m) the cant rate steps from 0 to 1/300 rad/m,
    // so the frame's roll rate steps by ṡ/300; the free car, levitated by nothing, must not
    // feel it: its world angular velocity and the velocity of a point 0.5 m below its
    // origin change by no more than their accelerations allow over one step.
    let mut spec = clothoid_spec(8.0, 4.0, 0.0, [0.0; 6]);
    spec["magnets"] = json!([]);
    spec["rails"] = json!([]);
    spec["gravity"] = json!([0.0, 0.0, 0.0]);
    let model = Model::from_json(&spec.to_string()).unwrap();
    let dt = 1e-4;
    let params = IntegrationParameters {
        dt,
        t_end: 1.0,
        output_dt: dt,
        ..Default::default()
    };
    let out = simulate(&model, &params, None).unwrap();
    let nb = model.tree.bodies.len();
    let at = |k: usize, field: &[f64]| -> Vector3<f64> {
        Vector3::new(
            field[3 * (k * nb + 1)],
            field[3 * (k * nb + 1) + 1],
            field[3 * (k * nb + 1) + 2],
        )
    };
    let mut worst_w: f64 = 0.0;
    let mut worst_v: f64 = 0.0;
    for k in 1..out.t.len() {
        worst_w = worst_w.max(
            (at(k, &out.body_angular_velocity) - at(k - 1, &out.body_angular_velocity)).norm(),
        );
        worst_v = worst_v.max((at(k, &out.body_velocity) - at(k - 1, &out.body_velocity)).norm());
    }
    // No force acts: the world motion is uniform, to rounding.
    eprintln!("free car across the joint: max sample-to-sample change |Δω| {worst_w:e} rad/s, |Δv| {worst_v:e} m/s");
    assert!(
        worst_w < 1e-12 && worst_v < 1e-12,
        "{worst_w:e} rad/s, {worst_v:e} m/s"
    );
    // The frame's roll rate did step: 4/300 rad/s.
    let frame = |k: usize| {
        Vector3::new(
            out.body_angular_velocity[3 * k * nb],
            out.body_angular_velocity[3 * k * nb + 1],
            out.body_angular_velocity[3 * k * nb + 2],
        )
    };
    let step = (frame(out.t.len() - 1) - frame(0)).norm();
    assert!(step > 0.9 * 4.0 / 300.0, "frame roll-rate change {step}");
}

#[test]
fn section_joints_are_breakpoints_and_leaving_the_alignment_ends_the_run() {
    let mut spec = clothoid_spec(2.0, 4.0, 0.0, [0.0; 6]);
    // The car welded to the track frame follows it exactly.
    spec["bodies"][1]["joint"] =
        json!({"type": "fixed", "parent": "track", "position": [0.1, 0.01, -0.02]});
    let model = Model::from_json(&spec.to_string()).unwrap();
    // Joints at 10 m and 40 m: crossed at (10 − 2)/4 and (40 − 2)/4 s.
    assert_eq!(model.breakpoints(), &[2.0, 9.5]);
    let params = IntegrationParameters {
        dt: 1e-3,
        t_end: 30.0,
        output_dt: 0.1,
        ..Default::default()
    };
    let out = simulate(&model, &params, None).unwrap();
    let last = out.events.last().unwrap();
    assert_eq!(last.kind.as_str(), "end_of_guideway");
    // The front magnets (1.6 m ahead of the frame) leave the 80 m alignment first
    // (the profiles end at 80 m too), at (80 − 2 − 1.6)/4 = 19.1 s, within a step.
    let expected = (80.0 - 2.0 - 1.6) / 4.0;
    assert!(
        (last.time - expected).abs() < 0.02,
        "{} at {} s, expected ≈ {expected} s",
        last.element,
        last.time
    );
}

#[test]
fn bad_guideway_specs_are_named() {
    let base = clothoid_spec(2.0, 4.0, 0.0, [0.0; 6]);
    let error = |edit: &dyn Fn(&mut Value)| -> String {
        let mut spec = base.clone();
        edit(&mut spec);
        Model::from_json(&spec.to_string()).unwrap_err().to_string()
    };
    let e = error(&|s| {
        s.as_object_mut()
            .unwrap()
            .remove("guideway")
            .map(|_| ())
            .unwrap()
    });
    assert!(e.contains("needs a `guideway`"), "{e}");
    let e = error(&|s| s["bodies"][0]["joint"]["s0"] = json!(90.0));
    assert!(e.contains("s0") && e.contains("[0, 80]"), "{e}");
    let e = error(&|s| s["bodies"][0]["mass"] = json!(1.0));
    assert!(e.contains("mass"), "{e}");
    let e = error(&|s| s["bodies"][0]["joint"]["parent"] = json!("car"));
    assert!(e.contains("parent") || e.contains("cycle"), "{e}");
    let e = error(&|s| s["rails"][0]["origin"] = json!([0.0, 1.0, 0.0]));
    assert!(e.contains("rails[up]") && e.contains("origin"), "{e}");
    let e = error(&|s| s["guideway"]["sections"][1]["length"] = json!(-1.0));
    assert!(e.contains("guideway.sections[1].length"), "{e}");
    let e = error(&|s| s["bodies"][1]["joint"]["speed"] = json!(3.0));
    assert!(e.contains("speed"), "{e}");
    let e = error(&|s| {
        s["rails"][0]
            .as_object_mut()
            .unwrap()
            .remove("track")
            .map(|_| ())
            .unwrap()
    });
    assert!(e.contains("lateral_profile"), "{e}");
}
