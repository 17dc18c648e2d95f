//! Criterion benchmark of the spline surfaces on a seed-like force-table grid: current
//! 0–55 A (12 knots), gap 6–14 mm (9 knots), lateral −15…15 mm (13 knots). Times one
//! evaluation with all first partials of the tricubic (lift of a tabulated magnet) and of
//! the bicubic (no lateral axis), at random points of the grid, on the uniform grid (O(1)
//! lookup) and on a slightly non-uniform one (binary search), and prints ns per
//! evaluation against two plain implementations run in the same process:
//!
//! - trilinear / bilinear interpolation with its partials (the cheap, C0 baseline);
//! - the same tensor-product spline built on the fly: 1-D not-a-knot splines along
//!   lateral for every (current, gap) line, then along gap, then along current.

use std::hint::black_box;
use std::time::Instant;

use _maglev::magnet::table::{ForceTable, TableSpec};
use _maglev::spline::{not_a_knot, value_slope, Bicubic, Tricubic};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};

/// Points per timed batch.
const N_POINTS: usize = 4096;

fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| a + (b - a) * k as f64 / (n - 1) as f64)
        .collect()
}

/// A smooth lift-like function [N] of current [A], gap [m], lateral [m].
fn lift(i: f64, c: f64, y: f64) -> f64 {
    let f = 2.4639e-4 * (i + 9.1).powi(2) / (c + 2.4e-3).powi(2);
    f * (1.0 - 0.3 * (y / 15e-3).powi(2))
}

struct Grid {
    current: Vec<f64>,
    gap: Vec<f64>,
    lateral: Vec<f64>,
    values3: Vec<f64>,
    values2: Vec<f64>,
}

impl Grid {
    fn new(jitter: f64) -> Self {
        // `jitter` moves the interior knots by that fraction of a spacing (non-uniform).
        let wobble = |mut k: Vec<f64>| {
            let n = k.len();
            let h = k[1] - k[0];
            for (j, v) in k.iter_mut().enumerate().take(n - 1).skip(1) {
                *v += jitter * h * if j % 2 == 0 { 1.0 } else { -1.0 };
            }
            k
        };
        let current = wobble(linspace(0.0, 55.0, 12));
        let gap = wobble(linspace(6e-3, 14e-3, 9));
        let lateral = wobble(linspace(-15e-3, 15e-3, 13));
        let mut values3 = Vec::new();
        let mut values2 = Vec::new();
        for &i in &current {
            for &c in &gap {
                values2.push(lift(i, c, 0.0));
                for &y in &lateral {
                    values3.push(lift(i, c, y));
                }
            }
        }
        Self {
            current,
            gap,
            lateral,
            values3,
            values2,
        }
    }

    fn tricubic(&self) -> Tricubic {
        Tricubic::new(&self.current, &self.gap, &self.lateral, &self.values3).unwrap()
    }

    /// A force table on the grid: lift, guidance and flux linkage (three tricubics
    /// sharing one cell lookup).
    fn table(&self) -> ForceTable {
        let guidance = self
            .values3
            .iter()
            .enumerate()
            .map(|(k, v)| -v * self.lateral[k % self.lateral.len()] / 0.03)
            .collect();
        let flux = self.values3.iter().map(|v| 1e-3 * v.sqrt()).collect();
        let spec = TableSpec {
            current: self.current.clone(),
            gap: self.gap.clone(),
            lateral: Some(self.lateral.clone()),
            lift: self.values3.clone(),
            guidance: Some(guidance),
            flux_linkage: Some(flux),
            provenance: String::new(),
        };
        ForceTable::from_spec("bench", &spec).unwrap()
    }

    fn bicubic(&self) -> Bicubic {
        Bicubic::new(&self.current, &self.gap, &self.values2).unwrap()
    }
}

/// Random points inside the grid (SplitMix64).
fn points(n: usize) -> Vec<[f64; 3]> {
    let mut state = 0x1234_5678_u64;
    let mut u = move || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| [55.0 * u(), 6e-3 + 8e-3 * u(), -15e-3 + 30e-3 * u()])
        .collect()
}

/// Cell index and local coordinate in [0, 1] on a (possibly non-uniform) axis.
#[inline]
fn cell(k: &[f64], x: f64) -> (usize, f64) {
    let i = (k.partition_point(|&v| v <= x).max(1) - 1).min(k.len() - 2);
    (i, (x - k[i]) / (k[i + 1] - k[i]))
}

/// Trilinear interpolation and its partials.
#[inline]
fn trilinear(g: &Grid, p: [f64; 3]) -> [f64; 4] {
    let (nc, nl) = (g.gap.len(), g.lateral.len());
    let (i, u) = cell(&g.current, p[0]);
    let (j, v) = cell(&g.gap, p[1]);
    let (k, w) = cell(&g.lateral, p[2]);
    let at = |a: usize, b: usize, c: usize| g.values3[((i + a) * nc + j + b) * nl + k + c];
    let (mut f, mut fu, mut fv, mut fw) = (0.0, 0.0, 0.0, 0.0);
    for a in 0..2 {
        for b in 0..2 {
            for c in 0..2 {
                let (wa, wb, wc) = (
                    if a == 1 { u } else { 1.0 - u },
                    if b == 1 { v } else { 1.0 - v },
                    if c == 1 { w } else { 1.0 - w },
                );
                let s = |x: usize| if x == 1 { 1.0 } else { -1.0 };
                let val = at(a, b, c);
                f += wa * wb * wc * val;
                fu += s(a) * wb * wc * val;
                fv += wa * s(b) * wc * val;
                fw += wa * wb * s(c) * val;
            }
        }
    }
    [
        f,
        fu / (g.current[i + 1] - g.current[i]),
        fv / (g.gap[j + 1] - g.gap[j]),
        fw / (g.lateral[k + 1] - g.lateral[k]),
    ]
}

/// Bilinear interpolation and its partials.
#[inline]
fn bilinear(g: &Grid, p: [f64; 3]) -> [f64; 3] {
    let nc = g.gap.len();
    let (i, u) = cell(&g.current, p[0]);
    let (j, v) = cell(&g.gap, p[1]);
    let at = |a: usize, b: usize| g.values2[(i + a) * nc + j + b];
    let (f00, f01, f10, f11) = (at(0, 0), at(0, 1), at(1, 0), at(1, 1));
    [
        (1.0 - u) * ((1.0 - v) * f00 + v * f01) + u * ((1.0 - v) * f10 + v * f11),
        ((1.0 - v) * (f10 - f00) + v * (f11 - f01)) / (g.current[i + 1] - g.current[i]),
        ((1.0 - u) * (f01 - f00) + u * (f11 - f10)) / (g.gap[j + 1] - g.gap[j]),
    ]
}

fn spline_1d(x: &[f64], y: &[f64], s: f64) -> (f64, f64) {
    let c = not_a_knot(x, y);
    let i = (x.partition_point(|&k| k <= s).max(1) - 1).min(c.len() - 1);
    value_slope(&c[i], s - x[i])
}

/// The tensor-product spline built on the fly from 1-D splines (lateral, gap, current).
fn on_the_fly(g: &Grid, p: [f64; 3]) -> [f64; 4] {
    let (nx, ny, nz) = (g.current.len(), g.gap.len(), g.lateral.len());
    let mut along_z = vec![(0.0, 0.0); nx * ny];
    for (ij, out) in along_z.iter_mut().enumerate() {
        *out = spline_1d(&g.lateral, &g.values3[ij * nz..(ij + 1) * nz], p[2]);
    }
    let mut col = [vec![0.0; nx], vec![0.0; nx], vec![0.0; nx]];
    let (mut line, mut dz) = (vec![0.0; ny], vec![0.0; ny]);
    for i in 0..nx {
        for j in 0..ny {
            (line[j], dz[j]) = along_z[i * ny + j];
        }
        let (a, b) = spline_1d(&g.gap, &line, p[1]);
        (col[0][i], col[1][i], col[2][i]) = (a, b, spline_1d(&g.gap, &dz, p[1]).0);
    }
    let (f, fx) = spline_1d(&g.current, &col[0], p[0]);
    [
        f,
        fx,
        spline_1d(&g.current, &col[1], p[0]).0,
        spline_1d(&g.current, &col[2], p[0]).0,
    ]
}

/// Best over `rounds` of the ns per call of `f` over `pts` (the best, not the median: the
/// 2-core machine is shared, and interference only ever adds time). The points pass
/// through `black_box` once per round, not per call: an opaque call inside the loop would
/// force the surface's fields to be reloaded at every evaluation, which a real caller does
/// not pay (measured: 47 instead of 34 ns for the tricubic).
#[inline(never)]
fn ns_per_eval(pts: &[[f64; 3]], rounds: usize, mut f: impl FnMut([f64; 3]) -> f64) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..rounds {
        let pts = black_box(pts);
        let start = Instant::now();
        let mut acc = 0.0;
        for &p in pts {
            acc += f(p);
        }
        black_box(acc);
        best = best.min(start.elapsed().as_secs_f64() * 1e9 / pts.len() as f64);
    }
    best
}

/// Sums of the tricubic's value and partials over `pts` (the criterion loops).
#[inline(never)]
fn sum_tricubic(t: &Tricubic, pts: &[[f64; 3]]) -> f64 {
    let mut acc = 0.0;
    for p in pts {
        let s = t.evaluate(p[0], p[1], p[2]);
        acc += s.value + s.d_dx + s.d_dy + s.d_dz;
    }
    acc
}

/// Sums of the bicubic's value and partials over `pts`.
#[inline(never)]
fn sum_bicubic(b: &Bicubic, pts: &[[f64; 3]]) -> f64 {
    let mut acc = 0.0;
    for p in pts {
        let s = b.evaluate(p[0], p[1]);
        acc += s.value + s.d_dx + s.d_dy;
    }
    acc
}

/// Sums of trilinear interpolation and its partials over `pts`.
#[inline(never)]
fn sum_trilinear(g: &Grid, pts: &[[f64; 3]]) -> f64 {
    pts.iter()
        .map(|&p| trilinear(g, p).iter().sum::<f64>())
        .sum()
}

/// Points along a slow path through the grid (a Lissajous figure, 0.1–0.3 % of each
/// range per step): consecutive lookups mostly hit the same cell, as in a time loop.
fn trajectory(n: usize) -> Vec<[f64; 3]> {
    (0..n)
        .map(|k| {
            let s = k as f64 / n as f64 * std::f64::consts::TAU;
            [
                27.5 + 27.4 * (2.0 * s).sin(),
                10e-3 + 3.99e-3 * (3.0 * s + 0.5).sin(),
                14.99e-3 * (s + 1.0).sin(),
            ]
        })
        .collect()
}

fn report(uniform: &Grid, jittered: &Grid, pts: &[[f64; 3]]) {
    let (t3, b2) = (uniform.tricubic(), uniform.bicubic());
    let (t3j, b2j) = (jittered.tricubic(), jittered.bicubic());
    assert!(t3.x().is_uniform() && t3.y().is_uniform() && t3.z().is_uniform());
    assert!(!t3j.x().is_uniform() && !t3j.y().is_uniform() && !t3j.z().is_uniform());
    let path = trajectory(pts.len());
    let few = &pts[..64];
    // The surfaces agree with the on-the-fly construction.
    for &p in few {
        let (a, b) = (t3.evaluate(p[0], p[1], p[2]), on_the_fly(uniform, p));
        assert!(
            (a.value - b[0]).abs() < 1e-9 * b[0].abs(),
            "{} vs {}",
            a.value,
            b[0]
        );
    }
    let tri = |t: &Tricubic, p: [f64; 3]| {
        let s = t.evaluate(p[0], p[1], p[2]);
        s.value + s.d_dx + s.d_dy + s.d_dz
    };
    let bi = |b: &Bicubic, p: [f64; 3]| {
        let s = b.evaluate(p[0], p[1]);
        s.value + s.d_dx + s.d_dy
    };
    // Each case: best of 41 rounds of all the points (see `ns_per_eval`),
    // repeated 7 times in alternation (so a drift of the machine's speed hits all alike);
    // the median of the 7 is reported.
    let rounds = 41;
    let table = uniform.table();
    let mut times = vec![Vec::new(); 10];
    for _ in 0..7 {
        let runs: [f64; 10] = [
            ns_per_eval(pts, rounds, |p| tri(&t3, p)),
            ns_per_eval(pts, rounds, |p| tri(&t3j, p)),
            ns_per_eval(&path, rounds, |p| tri(&t3, p)),
            ns_per_eval(pts, rounds, |p| bi(&b2, p)),
            ns_per_eval(pts, rounds, |p| bi(&b2j, p)),
            ns_per_eval(&path, rounds, |p| bi(&b2, p)),
            ns_per_eval(pts, rounds, |p| trilinear(uniform, p).iter().sum()),
            ns_per_eval(pts, rounds, |p| bilinear(uniform, p).iter().sum()),
            ns_per_eval(few, 3, |p| on_the_fly(uniform, p).iter().sum()),
            ns_per_eval(pts, rounds, |p| {
                let s = table.evaluate(p[0], p[1], p[2]);
                s.lift
                    + s.d_lift_d_gap
                    + s.guidance
                    + s.d_guidance_d_lateral
                    + s.flux_linkage
                    + s.d_flux_linkage_d_current
            }),
        ];
        for (t, r) in times.iter_mut().zip(runs) {
            t.push(r);
        }
    }
    let m: Vec<f64> = times
        .into_iter()
        .map(|mut v| {
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        })
        .collect();
    println!(
        "\nspline surfaces on the seed-like grid 12 × 9 × 13 (current × gap × lateral), ns per \
         evaluation of the value and all first partials:"
    );
    println!(
        "  tricubic, uniform grid (O(1) lookup), random points  {:7.1} ns  (target < 40 ns)",
        m[0]
    );
    println!(
        "  tricubic, non-uniform grid (bisection), random       {:7.1} ns",
        m[1]
    );
    println!(
        "  tricubic, uniform grid, along a slow path            {:7.1} ns",
        m[2]
    );
    println!(
        "  bicubic,  uniform grid, random points                {:7.1} ns  (target < 25 ns)",
        m[3]
    );
    println!(
        "  bicubic,  non-uniform grid, random                   {:7.1} ns",
        m[4]
    );
    println!(
        "  bicubic,  uniform grid, along a slow path            {:7.1} ns",
        m[5]
    );
    println!(
        "  plain trilinear (C0, searched), random points        {:7.1} ns  tricubic / trilinear = {:.2}",
        m[6],
        m[0] / m[6]
    );
    println!(
        "  plain bilinear (C0, searched), random points         {:7.1} ns  bicubic / bilinear = {:.2}",
        m[7],
        m[3] / m[7]
    );
    println!(
        "  tensor spline built on the fly from 1-D splines      {:7.0} ns  on the fly / tricubic = {:.0}",
        m[8],
        m[8] / m[0]
    );
    println!(
        "  force table: lift, guidance, flux linkage + partials  {:7.1} ns  (3 tricubics, one lookup)",
        m[9]
    );
}

fn bench(c: &mut Criterion) {
    let uniform = Grid::new(0.0);
    let jittered = Grid::new(0.1);
    let pts = points(N_POINTS);
    report(&uniform, &jittered, &pts);
    let (t3, b2) = (uniform.tricubic(), uniform.bicubic());
    let mut group = c.benchmark_group("spline");
    group.throughput(Throughput::Elements(N_POINTS as u64));
    group.bench_function("tricubic_uniform", |b| {
        b.iter(|| sum_tricubic(&t3, black_box(&pts)))
    });
    group.bench_function("bicubic_uniform", |b| {
        b.iter(|| sum_bicubic(&b2, black_box(&pts)))
    });
    group.bench_function("trilinear", |b| {
        b.iter(|| sum_trilinear(&uniform, black_box(&pts)))
    });
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(30)
        .measurement_time(std::time::Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
