//! The nearest-station lookup that seeds a rail projection for a body without a track
//! frame: the cell index returns exactly what a scan of every station returns, near the
//! alignment and far from it, on a 30 m and a 1 km guideway.

use _maglev::guideway::alignment::{Alignment, Section, STATION_CELL};
use nalgebra::Vector3;

/// A deterministic stream of uniform numbers in [0, 1) (64-bit LCG, top 53 bits).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Tangent, clothoid, arc (R = 60 m), clothoid, tangent, scaled to `length` [m].
fn alignment(length: f64) -> Alignment {
    let k = 1.0 / 60.0;
    let part = length / 5.0;
    Alignment::new(
        vec![
            Section::Tangent {
                length: part,
                cant: 0.0,
            },
            Section::Clothoid {
                length: part,
                curvature_start: 0.0,
                curvature_end: k,
                cant_start: 0.0,
                cant_end: 0.05,
            },
            Section::Arc {
                length: part,
                curvature: k,
                cant: 0.05,
            },
            Section::Clothoid {
                length: part,
                curvature_start: k,
                curvature_end: 0.0,
                cant_start: 0.05,
                cant_end: 0.0,
            },
            Section::Tangent {
                length: part,
                cant: 0.0,
            },
        ],
        (3.0, -2.0),
        0.3,
    )
    .unwrap()
}

#[test]
fn the_cell_lookup_returns_what_the_scan_returns() {
    let mut rng = Lcg(7);
    for length in [30.0, 1000.0] {
        let a = alignment(length);
        for k in 0..=200 {
            let p = a.evaluate(length * k as f64 / 200.0).unwrap().position;
            // Near the centre line (a vehicle's points) and far from it (the fallback).
            for spread in [0.5, 3.0, STATION_CELL, 40.0] {
                let r = Vector3::new(
                    p.x + spread * (2.0 * rng.next() - 1.0),
                    p.y + spread * (2.0 * rng.next() - 1.0),
                    rng.next(),
                );
                assert_eq!(
                    a.nearest_station(&r),
                    a.nearest_station_by_scan(&r),
                    "length {length} m, sample {k}, spread {spread} m"
                );
            }
        }
        // On the first station; and a point far beyond the whole alignment.
        let p = a.evaluate(0.0).unwrap().position;
        assert_eq!(a.nearest_station(&Vector3::new(p.x, p.y, 0.0)), 0.0);
        let far = Vector3::new(1e7, -1e7, 0.0);
        assert_eq!(a.nearest_station(&far), a.nearest_station_by_scan(&far));
    }
}
