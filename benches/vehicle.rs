//! Benchmark of the EMS urban car's whole curve run (seed 000's guideway at 80 km/h: 370 m
//! tangent, 60 m clothoid, 150 m of the R = 800 m curve, ±5 mm roughness, interactive
//! 25 m spans; ≈ 25.5 s simulated, RK4 at 1 ms, one core), saved by `benches/make_data.py`
//! as `data/vehicle_curve_*.json`: the real-time factor with the table and the linear law,
//! and where the time goes — the cost of a magnet segment (3 against 1 per magnet), of the
//! flexible spans (against a rigid guideway), of a bogie (5 against 4), and the fixed cost of
//! a run (the step bound).

use std::hint::black_box;
use std::time::Instant;

use _maglev::{simulate, IntegrationParameters, Method, Model};
use criterion::{criterion_group, criterion_main, Criterion};
use serde_json::Value;

struct Case {
    name: &'static str,
    model: Model,
    y0: Vec<f64>,
    t_end: f64,
}

fn value(text: &str) -> Value {
    serde_json::from_str(text).expect("a saved vehicle case")
}

fn case(name: &'static str, v: &Value) -> Case {
    Case {
        name,
        model: Model::from_json(&v["spec"].to_string()).expect("a valid spec"),
        y0: serde_json::from_value(v["y0"].clone()).expect("y0"),
        t_end: v["t_end"].as_f64().expect("t_end"),
    }
}

/// The same case with every magnet split into `n` segments.
fn with_segments(v: &Value, n: u64) -> Value {
    let mut v = v.clone();
    for m in v["spec"]["magnets"].as_array_mut().expect("magnets") {
        m["n_segments"] = Value::from(n);
    }
    v
}

/// The same case on a rigid guideway (the spans and their states removed).
fn rigid(v: &Value) -> Value {
    let mut v = v.clone();
    let names = Model::from_json(&v["spec"].to_string())
        .expect("a valid spec")
        .layout
        .names;
    let spec = &mut v["spec"];
    let rows: Vec<String> = spec["guideway"]["spans"]
        .as_array()
        .map(|rows| {
            rows.iter()
                .map(|r| format!("{}.", r["name"].as_str().unwrap()))
                .collect()
        })
        .unwrap_or_default();
    spec["guideway"]
        .as_object_mut()
        .expect("a guideway")
        .remove("spans");
    for r in spec["rails"].as_array_mut().expect("rails") {
        if let Some(track) = r["track"].as_object_mut() {
            track.remove("spans");
        }
    }
    let y0: Vec<Value> = v["y0"]
        .as_array()
        .expect("y0")
        .iter()
        .zip(&names)
        .filter(|(_, name)| !rows.iter().any(|row| name.starts_with(row.as_str())))
        .map(|(x, _)| x.clone())
        .collect();
    v["y0"] = Value::from(y0);
    v
}

/// The same car, rigid and smooth, on a tangent of `length` [m] (its spans, profiles and
/// their states removed), for 0.5 s.
fn on_tangent(v: &Value, length: f64) -> Value {
    let mut v = rigid(v);
    let spec = &mut v["spec"];
    spec["guideway"]["sections"] =
        serde_json::json!([{"type": "tangent", "length": length, "cant": 0.0}]);
    for r in spec["rails"].as_array_mut().expect("rails") {
        r.as_object_mut()
            .expect("a rail")
            .remove("vertical_profile");
    }
    v["t_end"] = Value::from(0.5);
    v
}

fn params(t_end: f64, check_step: bool) -> IntegrationParameters {
    IntegrationParameters {
        method: Method::Rk4,
        dt: 1e-3,
        t_end,
        output_dt: 0.005,
        check_step,
        ..Default::default()
    }
}

/// Median wall times [s] and step counts, the cases run in alternation `rounds` times.
fn timed(cases: &[&Case], check_step: bool, rounds: usize) -> Vec<(f64, u64)> {
    let mut times = vec![Vec::with_capacity(rounds); cases.len()];
    let mut steps = vec![0; cases.len()];
    for _ in 0..rounds {
        for (k, c) in cases.iter().enumerate() {
            let p = params(c.t_end, check_step);
            let start = Instant::now();
            let out = simulate(&c.model, &p, Some(&c.y0)).unwrap();
            times[k].push(start.elapsed().as_secs_f64());
            assert!(out.status.completed(), "{}: {:?}", c.name, out.status);
            steps[k] = out.n_steps;
        }
    }
    times
        .iter_mut()
        .zip(steps)
        .map(|(t, n)| {
            t.sort_by(f64::total_cmp);
            (t[rounds / 2], n)
        })
        .collect()
}

fn report(rounds: usize) -> (Case, Case) {
    let table_value = value(include_str!("data/vehicle_curve_table.json"));
    let table = case("table", &table_value);
    let linear = case(
        "linear",
        &value(include_str!("data/vehicle_curve_linear.json")),
    );
    let one_segment = case("table, 1 segment", &with_segments(&table_value, 1));
    let five = case(
        "table, 5 bogies",
        &value(include_str!("data/vehicle_curve_table_5_bogies.json")),
    );
    let stiff = case("table, rigid spans", &rigid(&table_value));
    let cases = [&table, &linear, &one_segment, &five, &stiff];
    let t = timed(&cases, true, rounds);
    // The fixed cost of a run: ten steps, less ten steps' worth of the long run.
    let short = Case {
        name: "table, 10 ms",
        model: table.model.clone(),
        y0: table.y0.clone(),
        t_end: 0.01,
    };
    let ten = timed(&[&short], true, rounds.max(3))[0];
    let per_step = |(time, steps): (f64, u64)| time / steps as f64 * 1e6;
    let (table_us, linear_us) = (per_step(t[0]), per_step(t[1]));
    println!(
        "vehicle curve run, {:.2} s simulated, RK4 1 ms, one core (medians of {rounds}):",
        table.t_end
    );
    for (c, &(time, steps)) in cases.iter().zip(&t) {
        println!(
            "  {:<18} {:>7.1} ms  {:>6.2} µs/step  real-time factor {:>5.1}  ({} states)",
            c.name,
            time * 1e3,
            per_step((time, steps)),
            c.t_end / time,
            c.model.n_state()
        );
    }
    println!(
        "  linear law / table law speed: {:.2}× (target: at most 1.3×)",
        table_us / linear_us
    );
    let magnets = table.model.magnets.len() as f64;
    let segment_ns = (table_us - per_step(t[2])) / (2.0 * magnets) / 4.0 * 1e3;
    println!(
        "  a magnet segment (table law, track rail, spans): {segment_ns:.0} ns per evaluation \
         (3 against 1 per magnet; 4 evaluations a step)"
    );
    let bogie_us = per_step(t[3]) - table_us;
    println!(
        "  a bogie (2 side frames, 4 magnets of 3 segments, 2 air springs, rods, LIMs and \
         anti-roll springs each side): {bogie_us:.2} µs/step; per side-frame body without its \
         segments {:.0} ns per evaluation",
        (bogie_us - 12.0 * 4.0 * segment_ns * 1e-3) / 2.0 / 4.0 * 1e3
    );
    println!(
        "  the flexible spans ({} modal states): {:.2} µs/step",
        table.model.n_state() - stiff.model.n_state(),
        table_us - per_step(t[4])
    );
    let fixed = ten.0 - ten.1 as f64 * table_us * 1e-6;
    // The marginal cost of a step on a short and a long guideway: runs of 0.5 and 0.25 s.
    let marginal = |length: f64| {
        let long = case("tangent", &on_tangent(&table_value, length));
        let half = Case {
            t_end: 0.25,
            name: "tangent, half",
            model: long.model.clone(),
            y0: long.y0.clone(),
        };
        let t = timed(&[&long, &half], true, rounds.max(3));
        (t[0].0 - t[1].0) / (t[0].1 - t[1].1) as f64 * 1e6
    };
    let (short_us, long_us) = (marginal(30.0), marginal(1000.0));
    println!(
        "  the rigid smooth car on a 30 m and a 1 km tangent: {short_us:.2} and {long_us:.2} \
         µs/step, ratio {:.3} (the lookups start from the track frame's cross-section, the \
         spans and profiles index by division: nothing scans the guideway)",
        long_us / short_us
    );
    println!(
        "  the fixed cost of a run (the RK4 step bound from the Jacobian and Schur form of {} \
         states, computed for the diagnostics with or without check_step): {:.1} ms, {:.1} % \
         of the whole run",
        table.model.n_state(),
        fixed * 1e3,
        100.0 * fixed / t[0].0
    );
    (table, linear)
}

fn bench(c: &mut Criterion) {
    let test_mode = std::env::args().any(|a| a == "--test");
    let (table, linear) = report(if test_mode { 1 } else { 5 });
    let mut group = c.benchmark_group("vehicle_curve_2s");
    group.sample_size(10);
    for case in [&table, &linear] {
        let p = params(2.0, false);
        group.bench_function(case.name, |b| {
            b.iter(|| simulate(black_box(&case.model), black_box(&p), Some(&case.y0)).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
