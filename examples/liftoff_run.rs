//! Runs a saved conveyor lift-off model many times, for profilers:
//! `liftoff_run [runs] [output_dt] [rigid|secondary|SPEC.json] [dt] [t_end]` (defaults: 20
//! runs, 0.01 s, rigid, 1e-4 s, 10 s).

use _maglev::{simulate, IntegrationParameters, Model};

fn main() {
    let spec = match std::env::args().nth(3).as_deref() {
        Some("secondary") => include_str!("../benches/data/conveyor_secondary.json").to_string(),
        Some("rigid") | None => include_str!("../benches/data/conveyor_liftoff.json").to_string(),
        Some(path) => std::fs::read_to_string(path).expect("a model spec file"),
    };
    let model = Model::from_json(&spec).unwrap();
    let runs: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(20);
    let output_dt: f64 = std::env::args()
        .nth(2)
        .and_then(|a| a.parse().ok())
        .unwrap_or(0.01);
    let number = |k: usize, default: f64| {
        std::env::args()
            .nth(k)
            .and_then(|a| a.parse().ok())
            .unwrap_or(default)
    };
    let params = IntegrationParameters {
        dt: number(4, 1e-4),
        t_end: number(5, 10.0),
        output_dt,
        ..Default::default()
    };
    let mut steps = 0;
    let start = std::time::Instant::now();
    for _ in 0..runs {
        steps += simulate(&model, &params, None).unwrap().n_steps;
    }
    let s = start.elapsed().as_secs_f64();
    println!("{runs} runs, {:.3} µs/step", s / steps as f64 * 1e6);
}
