//! Criterion benchmark of one 10 s conveyor lift-off run (the models the Python scenario
//! `maglev.scenarios.conveyor_liftoff` builds, saved by `benches/make_data.py` as
//! `benches/data/conveyor_liftoff.json` and, with secondary suspension,
//! `benches/data/conveyor_secondary.json`).
//!
//! Prints, besides criterion's timings, the cost per RK4 step and the real-time factor.

mod handwritten;

use std::hint::black_box;
use std::time::Instant;

use _maglev::{simulate, IntegrationParameters, Method, Model};
use criterion::{criterion_group, criterion_main, Criterion};

fn model() -> Model {
    let spec = include_str!("data/conveyor_liftoff.json");
    Model::from_json(spec).expect("the saved conveyor spec is valid")
}

/// The conveyor with secondary suspension (car body + four magnet bodies on guides).
fn secondary_model() -> Model {
    let spec = include_str!("data/conveyor_secondary.json");
    Model::from_json(spec).expect("the saved secondary-suspension spec is valid")
}

/// Cost per RK4 step of the 5-body secondary-suspension conveyor against the rigid one.
fn compare_secondary_with_rigid(rigid: &Model, secondary: &Model) {
    // 0.5 ms: the secondary model's guide end stops need dt <= 0.84 ms (RK4's step check).
    for dt in [5e-4, 1e-4] {
        let p = params(Method::Rk4, dt);
        let t_rigid = median_time(5, || {
            black_box(simulate(rigid, &p, None).unwrap());
        });
        let t_secondary = median_time(5, || {
            black_box(simulate(secondary, &p, None).unwrap());
        });
        let steps = 10.0 / dt;
        println!(
            "rk4 dt={dt:e}: secondary suspension (5 bodies) {:.3} µs/step, rigid {:.3} µs/step, \
             ratio {:.2}, real-time factor {:.0}",
            t_secondary / steps * 1e6,
            t_rigid / steps * 1e6,
            t_secondary / t_rigid,
            10.0 / t_secondary
        );
    }
}

fn params(method: Method, dt: f64) -> IntegrationParameters {
    IntegrationParameters {
        method,
        dt,
        t_end: 10.0,
        output_dt: 0.01,
        rtol: 1e-5,
        atol: 1e-8,
        ..Default::default()
    }
}

fn report(model: &Model, name: &str, p: &IntegrationParameters) {
    let runs = 5;
    let mut times = Vec::with_capacity(runs);
    let mut steps = 0;
    for _ in 0..runs {
        let start = Instant::now();
        let out = simulate(model, p, None).unwrap();
        times.push(start.elapsed().as_secs_f64());
        steps = out.n_steps;
    }
    times.sort_by(f64::total_cmp);
    let median = times[runs / 2];
    println!(
        "{name}: median {:.2} ms per 10 s run, {steps} steps, {:.3} µs/step, real-time factor {:.0}",
        median * 1e3,
        median / steps as f64 * 1e6,
        p.t_end / median
    );
}

/// Median wall time [s] of `runs` calls.
fn median_time(runs: usize, mut f: impl FnMut()) -> f64 {
    let mut times: Vec<f64> = (0..runs)
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[runs / 2]
}

/// The general engine against a hand-written special-case loop of the same model.
fn compare_with_handwritten(model: &Model) {
    let spec: serde_json::Value =
        serde_json::from_str(include_str!("data/conveyor_liftoff.json")).unwrap();
    let hand = handwritten::Conveyor::from_spec(&spec);
    for dt in [1e-3, 1e-4] {
        let p = params(Method::Rk4, dt);
        let t_engine = median_time(5, || {
            black_box(simulate(model, &p, None).unwrap());
        });
        let t_hand = median_time(5, || {
            black_box(hand.run(dt, 10.0));
        });
        // Agreement mid-ramp (t = 1.5 s), where the state is far from any rest point.
        let probe = IntegrationParameters {
            t_end: 1.5,
            output_dt: 1.5,
            ..p
        };
        let engine_gaps = simulate(model, &probe, None).unwrap().gap;
        let hand_gaps = hand.run(dt, 1.5).0;
        let diff = engine_gaps[4..]
            .iter()
            .zip(&hand_gaps)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let steps = 10.0 / dt;
        println!(
            "rk4 dt={dt:e}: engine {:.3} µs/step, hand-written loop {:.3} µs/step, \
             ratio engine/hand {:.2} (gaps at 1.5 s agree within {:.1e} m)",
            t_engine / steps * 1e6,
            t_hand / steps * 1e6,
            t_engine / t_hand,
            diff
        );
    }
}

/// What the run's checks cost: the up-front RK4 step check (a finite-difference Jacobian
/// and its eigenvalues per controller phase) against a whole 10 s run.
fn report_step_check(name: &str, model: &Model, dt: f64) {
    let y0 = model.initial_state().to_vec();
    let t_check = median_time(9, || {
        black_box(_maglev::simulate::stability::rk4_step_bound(
            model, &y0, 10.0,
        ));
    });
    let p = params(Method::Rk4, dt);
    let unchecked = IntegrationParameters {
        check_step: false,
        ..p
    };
    let t_run = median_time(5, || {
        black_box(simulate(model, &unchecked, None).unwrap());
    });
    println!(
        "{name}: step check {:.3} ms, a 10 s run at dt={dt:e} {:.2} ms: the check adds {:.2} %",
        t_check * 1e3,
        t_run * 1e3,
        100.0 * t_check / t_run
    );
}

fn bench(c: &mut Criterion) {
    let model = model();
    let secondary = secondary_model();
    report_step_check("rigid conveyor", &model, 1e-3);
    report_step_check("secondary suspension", &secondary, 5e-4);
    compare_with_handwritten(&model);
    compare_secondary_with_rigid(&model, &secondary);
    let cases = [
        ("rk4 dt=1ms", params(Method::Rk4, 1e-3)),
        ("rk4 dt=0.1ms", params(Method::Rk4, 1e-4)),
        ("dopri5 rtol=1e-5", params(Method::Dopri5, 1e-4)),
    ];
    for (name, p) in &cases {
        report(&model, name, p);
    }
    let mut group = c.benchmark_group("conveyor_liftoff_10s");
    group.sample_size(10);
    for (name, p) in &cases {
        group.bench_function(*name, |b| {
            b.iter(|| simulate(black_box(&model), black_box(p), None).unwrap())
        });
    }
    group.bench_function("secondary suspension rk4 dt=0.1ms", |b| {
        let p = params(Method::Rk4, 1e-4);
        b.iter(|| simulate(black_box(&secondary), black_box(&p), None).unwrap())
    });
    group.finish();

    let mut ws = model.workspace();
    let y = model.initial_state().to_vec();
    let mut rate = vec![0.0; y.len()];
    c.bench_function("derivative_into (rigid conveyor)", |b| {
        b.iter(|| model.derivative_into(1.5, black_box(&y), &mut rate, &mut ws))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
