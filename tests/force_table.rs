//! Tests of the force-table law data (`maglev::magnet::table`): the symmetry extension of
//! a lateral grid given for non-negative offsets, a table sampled from the analytic EM-PM
//! law against the law, the equilibrium current, clamping, and the validation errors.

use _maglev::magnet::table::{ForceTable, TableSpec};

/// EM-PM hybrid law constants (seed 001): F = k (i + i_pm)² / (c + c_pm)².
const K: f64 = 2.4639e-4;
const I_PM: f64 = 9.1;
const C_PM: f64 = 2.4e-3;

fn law(i: f64, c: f64) -> [f64; 3] {
    let (a, b) = (i + I_PM, c + C_PM);
    let f = K * a * a / (b * b);
    [f, 2.0 * K * a / (b * b), -2.0 * f / b]
}

/// Flux linkage of the same law, ψ = 2 k a / b, and its partials.
fn flux(i: f64, c: f64) -> [f64; 3] {
    let (a, b) = (i + I_PM, c + C_PM);
    [2.0 * K * a / b, 2.0 * K / b, -2.0 * K * a / (b * b)]
}

fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| a + (b - a) * k as f64 / (n - 1) as f64)
        .collect()
}

/// Gap knots 0.5 … 8 mm, uniform in log(c + c_pm) (the law's scale varies with c + c_pm).
fn graded_gap(n: usize) -> Vec<f64> {
    let (b0, b1) = (0.5e-3 + C_PM, 8e-3 + C_PM);
    let mut g: Vec<f64> = (0..n)
        .map(|k| b0 * (b1 / b0).powf(k as f64 / (n - 1) as f64) - C_PM)
        .collect();
    (g[0], g[n - 1]) = (0.5e-3, 8e-3);
    g
}

fn law_table(n_current: usize, gap: Vec<f64>) -> (TableSpec, ForceTable) {
    let current = linspace(-10.0, 10.0, n_current);
    let mut lift = Vec::new();
    let mut psi = Vec::new();
    for &i in &current {
        for &c in &gap {
            lift.push(law(i, c)[0]);
            psi.push(flux(i, c)[0]);
        }
    }
    let spec = TableSpec {
        current,
        gap,
        lateral: None,
        lift,
        guidance: None,
        flux_linkage: Some(psi),
        provenance: "analytic EM-PM law".into(),
    };
    let table = ForceTable::from_spec("law", &spec).unwrap();
    (spec, table)
}

/// A table on a lateral grid of non-negative offsets: lift and flux even, guidance odd
/// (restoring), from smooth closed forms.
fn lateral_spec() -> TableSpec {
    let current = linspace(0.0, 20.0, 6);
    let gap = linspace(4e-3, 12e-3, 5);
    let lateral = vec![0.0, 1e-3, 2.5e-3, 5e-3, 8e-3];
    let (mut lift, mut guidance, mut psi) = (Vec::new(), Vec::new(), Vec::new());
    for &i in &current {
        for &c in &gap {
            for &y in &lateral {
                let f = 3.0 * (i + 5.0).powi(2) / (c * 1e3).powi(2);
                lift.push(f * (1.0 - 5e3 * y * y));
                guidance.push(-f * (y / 0.01).atan());
                psi.push(0.01 * (i + 5.0) / (c * 1e3) * (1.0 + 50.0 * y * y));
            }
        }
    }
    TableSpec {
        current,
        gap,
        lateral: Some(lateral),
        lift,
        guidance: Some(guidance),
        flux_linkage: Some(psi),
        provenance: String::new(),
    }
}

#[test]
fn a_lateral_grid_from_zero_is_mirrored() {
    let spec = lateral_spec();
    let t = ForceTable::from_spec("t", &spec).unwrap();
    assert!(t.has_lateral() && t.has_guidance() && t.has_flux_linkage() && t.is_mirrored());
    assert_eq!(t.lateral_range(), Some((-8e-3, 8e-3)));
    assert_eq!(
        (t.current_range(), t.gap_range()),
        ((0.0, 20.0), (4e-3, 12e-3))
    );
    let mut worst: f64 = 0.0;
    for &(i, c) in &[(0.0, 4e-3), (7.3, 5.1e-3), (13.0, 9.99e-3), (20.0, 12e-3)] {
        for &y in &[1e-4, 1e-3, 2.2e-3, 4.9e-3, 6.5e-3, 8e-3] {
            let (p, m) = (t.evaluate(i, c, y), t.evaluate(i, c, -y));
            assert_eq!(p.out_of_range, [false; 3]);
            assert_eq!(m.out_of_range, [false; 3]);
            let scale = p.lift.abs() + 1.0;
            let pairs = [
                (p.lift, m.lift),                                          // even
                (p.d_lift_d_current, m.d_lift_d_current),                  // even
                (p.d_lift_d_lateral, -m.d_lift_d_lateral),                 // odd
                (p.guidance, -m.guidance),                                 // odd
                (p.d_guidance_d_gap, -m.d_guidance_d_gap),                 // odd
                (p.d_guidance_d_lateral, m.d_guidance_d_lateral),          // even
                (p.flux_linkage, m.flux_linkage),                          // even
                (p.d_flux_linkage_d_lateral, -m.d_flux_linkage_d_lateral), // odd
            ];
            for (k, (a, b)) in pairs.into_iter().enumerate() {
                let e = (a - b).abs() / (a.abs() + scale * 1e-3);
                worst = worst.max(e);
                assert!(e < 1e-12, "pair {k} at ({i}, {c}, ±{y}): {a} vs {b}");
            }
            // Restoring guidance.
            assert!(p.guidance < 0.0 && m.guidance > 0.0);
        }
        let z = t.evaluate(i, c, 0.0);
        assert_eq!(z.guidance, 0.0);
        assert!(z.d_lift_d_lateral.abs() < 1e-9 * z.lift.abs().max(1.0));
        assert!(z.d_guidance_d_lateral < 0.0);
    }
    println!("mirror symmetry: worst relative asymmetry {worst:.1e}");
    // The given samples are reproduced on both sides.
    let nl = 5;
    for (k, &y) in spec.lateral.as_ref().unwrap().iter().enumerate() {
        let (i, c) = (spec.current[2], spec.gap[3]);
        let v = (2 * 5 + 3) * nl + k;
        let g = spec.guidance.as_ref().unwrap()[v];
        assert!((t.evaluate(i, c, y).lift - spec.lift[v]).abs() < 1e-9 * spec.lift[v].abs());
        assert!((t.evaluate(i, c, -y).lift - spec.lift[v]).abs() < 1e-9 * spec.lift[v].abs());
        assert!((t.evaluate(i, c, -y).guidance + g).abs() <= 1e-9 * g.abs().max(1e-9));
    }
    // A lateral grid not starting at 0 is used as given.
    let mut shifted = spec.clone();
    shifted.lateral = Some(vec![-2e-3, 1e-3, 2.5e-3, 5e-3, 8e-3]);
    let s = ForceTable::from_spec("t", &shifted).unwrap();
    assert!(!s.is_mirrored() && s.lateral_range() == Some((-2e-3, 8e-3)));
    assert_eq!(
        s.evaluate(1.0, 5e-3, -3e-3).out_of_range,
        [false, false, true]
    );
}

/// Largest errors of a law table on a 201 × 301 sample of its range: lift, ∂/∂i, ∂/∂c,
/// flux, ∂/∂i, ∂/∂c, each relative to the quantity's size at this gap and the largest
/// current (F vanishes at i = −i_pm, where a pointwise relative error means nothing).
fn law_errors(t: &ForceTable) -> [f64; 6] {
    let mut worst = [0.0_f64; 6];
    for a in 0..=200 {
        for b in 0..=300 {
            let (i, c) = (
                -10.0 + 0.1 * a as f64,
                (0.5e-3 + (8e-3 - 0.5e-3) * b as f64 / 300.0).min(t.gap_range().1),
            );
            let s = t.evaluate(i, c, 0.0);
            assert_eq!(s.out_of_range, [false; 3]);
            assert_eq!((s.d_lift_d_lateral, s.guidance), (0.0, 0.0));
            let (f, p, fs, ps) = (law(i, c), flux(i, c), law(10.0, c), flux(10.0, c));
            let errs = [
                (s.lift - f[0]).abs() / fs[0],
                (s.d_lift_d_current - f[1]).abs() / fs[1],
                (s.d_lift_d_gap - f[2]).abs() / fs[2].abs(),
                (s.flux_linkage - p[0]).abs() / ps[0],
                (s.d_flux_linkage_d_current - p[1]).abs() / ps[1],
                (s.d_flux_linkage_d_gap - p[2]).abs() / ps[2].abs(),
            ];
            for (w, e) in worst.iter_mut().zip(errs) {
                *w = w.max(e);
            }
        }
    }
    worst
}

#[test]
fn a_table_of_the_analytic_law_reproduces_it() {
    // Current: the law is quadratic in current, so the spline is exact along it (21 knots,
    // 1 A); gap: 1/(c + c_pm)², 31 knots uniform (0.25 mm) or graded (uniform in
    // log(c + c_pm)), and 61 graded knots for the convergence order.
    let (_, uniform) = law_table(21, linspace(0.5e-3, 8e-3, 31));
    assert!(!uniform.has_lateral() && !uniform.has_guidance() && uniform.has_flux_linkage());
    assert_eq!(uniform.provenance(), "analytic EM-PM law");
    let (_, graded) = law_table(21, graded_gap(31));
    let (_, fine) = law_table(21, graded_gap(61));
    let cases = [
        ("uniform 21 × 31", law_errors(&uniform)),
        ("graded 21 × 31", law_errors(&graded)),
        ("graded 21 × 61", law_errors(&fine)),
    ];
    for (name, w) in &cases {
        println!(
            "EM-PM law, {name} table: max relative error lift {:.1e}, ∂/∂i {:.1e}, \
             ∂/∂c {:.1e}; flux {:.1e}, ∂/∂i {:.1e}, ∂/∂c {:.1e}",
            w[0], w[1], w[2], w[3], w[4], w[5]
        );
    }
    let [(_, u), (_, g), (_, f)] = cases;
    // Measured (lift, ∂/∂i, ∂/∂c; flux, ∂/∂i, ∂/∂c): uniform 1.2e-4, 1.2e-4, 4.3e-3;
    // 2.5e-5, 2.5e-5, 1.9e-3 (worst at the smallest gap); graded 1.2e-5, 1.2e-5, 9.6e-4;
    // 2.4e-6, 2.4e-6, 3.7e-4; graded 61 knots 7.3e-7, 7.3e-7, 1.1e-4; 1.4e-7, 1.4e-7,
    // 4.4e-5.
    assert!(u[0] < 2e-4 && u[1] < 2e-4 && u[2] < 6e-3, "uniform {u:?}");
    assert!(u[3] < 4e-5 && u[4] < 4e-5 && u[5] < 3e-3, "uniform {u:?}");
    assert!(
        g.iter().zip(&u).all(|(g, u)| g < u),
        "graded {g:?} vs uniform {u:?}"
    );
    // O(h⁴) in the values, O(h³) in the slope: doubling the knots gains ≥ 2⁴ and ≥ 2³.
    assert!(f[0] < g[0] / 12.0 && f[3] < g[3] / 12.0, "{g:?} → {f:?}");
    assert!(f[2] < g[2] / 6.0 && f[5] < g[5] / 6.0, "{g:?} → {f:?}");
}

#[test]
fn equilibrium_current_inverts_the_lift() {
    let (_, mut t) = law_table(21, graded_gap(31));
    for &(i, c) in &[(0.0, 5e-3), (2.5, 6e-3), (-4.0, 3e-3), (9.5, 7.9e-3)] {
        let force = t.evaluate(i, c, 0.0).lift;
        let got = t.equilibrium_current(force, c, 0.0).unwrap();
        assert!((got - i).abs() < 1e-9, "{got} vs {i}");
        // Against the law itself: the table's error in current.
        let exact = (force / K).sqrt() * (c + C_PM) - I_PM;
        assert!((got - exact).abs() < 1e-3, "{got} vs law {exact}");
    }
    // F(−8.7) = F(−9.5): the rising branch (−8.7) is taken.
    let force = t.evaluate(-8.7, 5e-3, 0.0).lift;
    let got = t.equilibrium_current(force, 5e-3, 0.0).unwrap();
    assert!((got + 8.7).abs() < 1e-9, "{got}");
    // Outside the lift's range, gap outside, or NaN: none.
    assert_eq!(t.equilibrium_current(-1.0, 5e-3, 0.0), None);
    assert_eq!(t.equilibrium_current(1e6, 5e-3, 0.0), None);
    assert_eq!(t.equilibrium_current(100.0, 9e-3, 0.0), None);
    assert_eq!(t.equilibrium_current(f64::NAN, 5e-3, 0.0), None);
    // The scale applies to the lift solved for.
    let force = t.evaluate(2.0, 5e-3, 0.0).lift;
    t.scale = 0.5;
    let got = t.equilibrium_current(0.5 * force, 5e-3, 0.0).unwrap();
    assert!((got - 2.0).abs() < 1e-9);
    let half = t.evaluate(2.0, 5e-3, 0.0);
    assert!((half.lift - 0.5 * force).abs() < 1e-12 * force);

    // A falling root of smaller magnitude loses against a rising one: lift (i − 3)² has
    // lift 1 at i = 2 (falling) and 4 (rising).
    let current = linspace(-5.0, 10.0, 16);
    let gap = vec![1e-3, 2e-3, 3e-3, 4e-3];
    let lift = current
        .iter()
        .flat_map(|&i| gap.iter().map(move |_| (i - 3.0) * (i - 3.0)))
        .collect();
    let spec = TableSpec {
        current,
        gap,
        lateral: None,
        lift,
        guidance: None,
        flux_linkage: None,
        provenance: String::new(),
    };
    let q = ForceTable::from_spec("q", &spec).unwrap();
    assert!((q.equilibrium_current(1.0, 2.5e-3, 0.0).unwrap() - 4.0).abs() < 1e-12);
    // Lift 0 at the turning point i = 3, within rounding.
    let at_min = q.equilibrium_current(0.0, 2.5e-3, 0.0).unwrap();
    assert!((at_min - 3.0).abs() < 1e-6, "{at_min}");
}

#[test]
fn out_of_range_is_clamped_and_flagged() {
    let (_, t) = law_table(21, linspace(0.5e-3, 8e-3, 31));
    let edge = t.evaluate(10.0, 0.5e-3, 0.0);
    let s = t.evaluate(12.0, 0.1e-3, 5.0);
    assert_eq!(s.out_of_range, [true, true, false]);
    assert!(s.any_out_of_range());
    assert_eq!(
        (s.lift, s.d_lift_d_current, s.d_lift_d_gap),
        (edge.lift, 0.0, 0.0)
    );
    let s = t.evaluate(3.0, 9e-3, 0.0);
    assert_eq!(s.out_of_range, [false, true, false]);
    assert_eq!(
        s.d_lift_d_current,
        t.evaluate(3.0, 8e-3, 0.0).d_lift_d_current
    );
    let s = t.evaluate(f64::NAN, 5e-3, 0.0);
    assert!(s.out_of_range[0] && s.lift.is_nan());
    let m = ForceTable::from_spec("t", &lateral_spec()).unwrap();
    let s = m.evaluate(5.0, 6e-3, -9e-3);
    assert_eq!(s.out_of_range, [false, false, true]);
    assert_eq!(s.d_guidance_d_lateral, 0.0);
    assert_eq!(s.guidance, m.evaluate(5.0, 6e-3, -8e-3).guidance);
}

fn err(spec: &TableSpec) -> String {
    ForceTable::from_spec("magnets[fl].law", spec)
        .unwrap_err()
        .to_string()
}

#[test]
fn invalid_tables_are_named() {
    let (good, _) = law_table(5, linspace(0.5e-3, 8e-3, 6));
    // A hole: one value missing.
    let mut s = good.clone();
    s.lift.pop();
    let e = err(&s);
    assert!(
        e.starts_with("magnets[fl].law.lift")
            && e.contains("29 values")
            && e.contains("5 × 6 = 30"),
        "{e}"
    );
    // A duplicate knot.
    let mut s = good.clone();
    s.gap[3] = s.gap[2];
    let e = err(&s);
    assert!(
        e.starts_with("magnets[fl].law.gap[3]") && e.contains("strictly increasing"),
        "{e}"
    );
    // A non-monotonic knot.
    let mut s = good.clone();
    s.current.swap(1, 2);
    let e = err(&s);
    assert!(
        e.starts_with("magnets[fl].law.current[2]") && e.contains("= -5.0:"),
        "{e}"
    );
    // A NaN value, named with its grid point.
    let mut s = good.clone();
    s.flux_linkage.as_mut().unwrap()[17] = f64::NAN;
    let e = err(&s);
    assert!(
        e.starts_with("magnets[fl].law.flux_linkage[17]")
            && e.contains("= nan")
            && e.contains("current[2]")
            && e.contains("gap[5]"),
        "{e}"
    );
    let mut s = good.clone();
    s.lift[3] = f64::INFINITY;
    assert!(err(&s).starts_with("magnets[fl].law.lift[3]"));
    // A negative gap, a single knot, a NaN knot.
    let mut s = good.clone();
    s.gap[0] = -1e-3;
    assert!(err(&s).starts_with("magnets[fl].law.gap[0]"));
    let mut s = good.clone();
    s.current[4] = f64::NAN;
    assert!(err(&s).starts_with("magnets[fl].law.current[4]"));
    // Guidance without lateral knots.
    let mut s = good.clone();
    s.guidance = Some(s.lift.clone());
    let e = err(&s);
    assert!(
        e.starts_with("magnets[fl].law.guidance") && e.contains("lateral"),
        "{e}"
    );
    // Mirrored guidance that is not 0 at offset 0.
    let mut s = lateral_spec();
    s.guidance.as_mut().unwrap()[5 * 7] = 3.0;
    let e = err(&s);
    assert!(
        e.starts_with("magnets[fl].law.guidance[35]") && e.contains("lateral[0] = 0 m"),
        "{e}"
    );
    // Lateral: wrong length, single knot.
    let mut s = lateral_spec();
    s.lateral.as_mut().unwrap().pop();
    let e = err(&s);
    assert!(
        e.starts_with("magnets[fl].law.lift") && e.contains("6 × 5 × 4 = 120"),
        "{e}"
    );
    let mut s = lateral_spec();
    s.lateral = Some(vec![0.0]);
    assert!(err(&s).starts_with("magnets[fl].law.lateral"));
}

#[test]
fn the_spec_reads_from_json_and_refuses_unknown_fields() {
    let text = r#"{"current": [0, 1], "gap": [0.001, 0.002], "lift": [1, 2, 3, 4]}"#;
    let spec: TableSpec = serde_json::from_str(text).unwrap();
    assert!(spec.lateral.is_none() && spec.provenance.is_empty());
    let t = ForceTable::from_spec("t", &spec).unwrap();
    // Bilinear on a 2 × 2 grid.
    let s = t.evaluate(0.5, 0.0015, 0.0);
    assert!((s.lift - 2.5).abs() < 1e-12 && (s.d_lift_d_current - 2.0).abs() < 1e-12);
    assert!((s.d_lift_d_gap - 1000.0).abs() < 1e-9);
    let bad = r#"{"current": [0, 1], "gap": [0.001, 0.002], "lift": [1, 2, 3, 4], "lfit": []}"#;
    let e = serde_json::from_str::<TableSpec>(bad)
        .unwrap_err()
        .to_string();
    assert!(e.contains("lfit"), "{e}");
    let round = serde_json::to_string(&spec).unwrap();
    assert_eq!(serde_json::from_str::<TableSpec>(&round).unwrap(), spec);
}
