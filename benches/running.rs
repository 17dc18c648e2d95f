//! Benchmark of the conveyor with secondary suspension running at 3 m/s over 30 m of
//! irregular rail (10 s; saved by `benches/make_data.py` as `data/conveyor_running.json`),
//! of the same run on flat rails, to measure what the guideway lookups cost, and of the
//! same run riding a track frame through a canted curve (R = 30 m, `conveyor_running_curve`),
//! and of the nearest-station lookup that starts a rail projection without a track frame,
//! on a 30 m and a 1 km alignment (the cell index against a scan of every station).

use std::hint::black_box;
use std::time::Instant;

use _maglev::{simulate, IntegrationParameters, Method, Model};
use criterion::{criterion_group, criterion_main, Criterion};

struct Case {
    model: Model,
    y0: Vec<f64>,
    t_end: f64,
}

fn case(text: &str) -> Case {
    let value: serde_json::Value = serde_json::from_str(text).expect("a saved running case");
    Case {
        model: Model::from_json(&value["spec"].to_string()).expect("a valid spec"),
        y0: serde_json::from_value(value["y0"].clone()).expect("y0"),
        t_end: value["t_end"].as_f64().expect("t_end"),
    }
}

fn params(method: Method, dt: f64, t_end: f64) -> IntegrationParameters {
    IntegrationParameters {
        method,
        dt,
        t_end,
        output_dt: 0.01,
        rtol: 1e-5,
        atol: 1e-8,
        ..Default::default()
    }
}

/// Wall time [s] and step count of one run.
fn once(c: &Case, p: &IntegrationParameters) -> (f64, u64) {
    let start = Instant::now();
    let out = simulate(&c.model, p, Some(&c.y0)).unwrap();
    assert!(
        out.events.is_empty(),
        "the benchmark run should not raise events"
    );
    (start.elapsed().as_secs_f64(), out.n_steps)
}

/// Median wall times [s] and step counts of the cases, run in alternation `rounds` times
/// (so that a drift of the machine's speed affects all alike).
fn timed(cases: &[&Case], p: &IntegrationParameters, rounds: usize) -> Vec<(f64, u64)> {
    let mut times = vec![Vec::with_capacity(rounds); cases.len()];
    let mut steps = vec![0; cases.len()];
    for _ in 0..rounds {
        for (k, c) in cases.iter().enumerate() {
            let (t, n) = once(c, p);
            times[k].push(t);
            steps[k] = n;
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

/// A tangent–arc–tangent alignment of `length` [m] (R = 200 m).
fn alignment(length: f64) -> _maglev::guideway::alignment::Alignment {
    use _maglev::guideway::alignment::{Alignment, Section};
    let third = length / 3.0;
    Alignment::new(
        vec![
            Section::Tangent {
                length: third,
                cant: 0.0,
            },
            Section::Arc {
                length: third,
                curvature: 1.0 / 200.0,
                cant: 0.0,
            },
            Section::Tangent {
                length: third,
                cant: 0.0,
            },
        ],
        (0.0, 0.0),
        0.0,
    )
    .expect("a valid alignment")
}

/// Nanoseconds per nearest-station lookup of points along the alignment, by the cell
/// index and by the scan, on 30 m and 1 km.
fn report_station_lookup() {
    let mut per = Vec::new();
    for length in [30.0, 1000.0] {
        let a = alignment(length);
        let points: Vec<nalgebra::Vector3<f64>> = (0..1000)
            .map(|k| {
                let p = a.evaluate(length * k as f64 / 1000.0).unwrap().position;
                nalgebra::Vector3::new(p.x + 0.3, p.y - 0.4, 0.0)
            })
            .collect();
        let time = |f: &dyn Fn(&nalgebra::Vector3<f64>) -> f64| {
            let mut runs: Vec<f64> = (0..7)
                .map(|_| {
                    let start = Instant::now();
                    for p in &points {
                        black_box(f(black_box(p)));
                    }
                    start.elapsed().as_secs_f64() / points.len() as f64 * 1e9
                })
                .collect();
            runs.sort_by(f64::total_cmp);
            runs[3]
        };
        let cell = time(&|p| a.nearest_station(p));
        let scan = time(&|p| a.nearest_station_by_scan(p));
        println!("nearest station on {length} m: cell index {cell:.1} ns, scan {scan:.1} ns");
        per.push(cell);
    }
    println!(
        "nearest station: 1 km / 30 m cost ratio {:.2} (cell index; the scan grows with length)",
        per[1] / per[0]
    );
}

fn bench(c: &mut Criterion) {
    report_station_lookup();
    let running = case(include_str!("data/conveyor_running.json"));
    let flat = case(include_str!("data/conveyor_running_flat.json"));
    let curved = case(include_str!("data/conveyor_running_curve.json"));
    for (name, method, dt) in [
        ("rk4 dt=1ms", Method::Rk4, 1e-3),
        ("rk4 dt=0.1ms", Method::Rk4, 1e-4),
        ("dopri5 rtol=1e-5", Method::Dopri5, 1e-4),
    ] {
        let p = params(method, dt, running.t_end);
        let timings = timed(&[&running, &flat, &curved], &p, 9);
        let [(t_run, steps), (t_flat, flat_steps), (t_curve, curve_steps)] = timings[..] else {
            unreachable!("three cases")
        };
        println!(
            "running 3 m/s, 30 m, secondary suspension, {name}: {:.2} ms, {steps} steps, \
             {:.3} µs/step, real-time factor {:.0}; flat rails {:.3} µs/step: guideway \
             lookups {:.1} % of a step (per-step costs compared)",
            t_run * 1e3,
            t_run / steps as f64 * 1e6,
            running.t_end / t_run,
            t_flat / flat_steps as f64 * 1e6,
            100.0 * (1.0 - (t_flat / flat_steps as f64) / (t_run / steps as f64))
        );
        println!(
            "  the same through the R = 30 m canted curve on a track frame: {:.2} ms, \
             {:.3} µs/step, real-time factor {:.0}; guideway lookups (alignment and \
             profiles) {:.1} % of a step against the flat straight rails",
            t_curve * 1e3,
            t_curve / curve_steps as f64 * 1e6,
            curved.t_end / t_curve,
            100.0 * (1.0 - (t_flat / flat_steps as f64) / (t_curve / curve_steps as f64))
        );
    }
    let mut group = c.benchmark_group("conveyor_running_10s");
    group.sample_size(10);
    for (name, case) in [
        ("irregular rails", &running),
        ("flat rails", &flat),
        ("canted curve", &curved),
    ] {
        let p = params(Method::Rk4, 1e-3, case.t_end);
        group.bench_function(name, |b| {
            b.iter(|| simulate(black_box(&case.model), black_box(&p), Some(&case.y0)).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
