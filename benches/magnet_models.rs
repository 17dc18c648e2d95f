//! Cost of the magnet models in one 10 s conveyor lift-off (RK4): the analytic EM-PM law
//! with the ideal current driver against the force table (bicubic spline surfaces) and the
//! voltage-driven coil, each alone, together, and sampled at 5 kHz with a one-sample delay.
//! The models are the Python scenario's, saved by `benches/make_data.py`.
//!
//! Prints the median cost per step of each variant, measured in alternation with the
//! analytic baseline, and the ratio to it (target: table + voltage coil within 1.3×).

use std::hint::black_box;
use std::time::Instant;

use _maglev::{simulate, IntegrationParameters, Method, Model};
use criterion::{criterion_group, criterion_main, Criterion};

fn load(spec: &str) -> Model {
    Model::from_json(spec).expect("a saved spec is valid")
}

fn params(dt: f64) -> IntegrationParameters {
    IntegrationParameters {
        method: Method::Rk4,
        dt,
        t_end: 10.0,
        output_dt: 0.01,
        ..Default::default()
    }
}

fn run_time(model: &Model, p: &IntegrationParameters) -> f64 {
    let start = Instant::now();
    black_box(simulate(model, p, None).unwrap());
    start.elapsed().as_secs_f64()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn compare(baseline: &Model, variants: &[(&str, Model)]) {
    for dt in [1e-3, 1e-4] {
        let p = params(dt);
        let steps = p.t_end / dt;
        for (name, model) in variants {
            let (mut base, mut this, mut ratios) = (Vec::new(), Vec::new(), Vec::new());
            for _ in 0..9 {
                let b = run_time(baseline, &p);
                let t = run_time(model, &p);
                base.push(b);
                this.push(t);
                ratios.push(t / b);
            }
            let n = simulate(model, &p, None).unwrap().n_steps as f64;
            println!(
                "rk4 dt={dt:e}: {name}: {:.3} µs per step ({n} steps), analytic + ideal driver \
                 {:.3} µs per step, ratio {:.2} (median of 9 alternating pairs)",
                median(this) / n * 1e6,
                median(base) / steps * 1e6,
                median(ratios)
            );
        }
    }
}

fn bench(c: &mut Criterion) {
    let baseline = load(include_str!("data/conveyor_liftoff.json"));
    let variants = [
        (
            "table + voltage coil",
            load(include_str!("data/conveyor_table_voltage.json")),
        ),
        (
            "table + ideal driver",
            load(include_str!("data/conveyor_table_current.json")),
        ),
        (
            "analytic + voltage coil",
            load(include_str!("data/conveyor_empm_voltage.json")),
        ),
        (
            "table + voltage coil, sampled 5 kHz with delay",
            load(include_str!("data/conveyor_table_voltage_sampled.json")),
        ),
    ];
    compare(&baseline, &variants);
    let mut group = c.benchmark_group("magnet_models_10s_rk4_1ms");
    group.sample_size(10);
    let p = params(1e-3);
    group.bench_function("analytic + ideal driver", |b| {
        b.iter(|| simulate(black_box(&baseline), black_box(&p), None).unwrap())
    });
    for (name, model) in &variants {
        group.bench_function(*name, |b| {
            b.iter(|| simulate(black_box(model), black_box(&p), None).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
