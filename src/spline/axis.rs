//! One axis of a rectilinear grid: validated knots, the uniform-grid fast path and the
//! allocation-free cell lookup with clamping to the grid's ends.

use crate::error::{MaglevError, Result};

/// Largest deviation of a knot from the uniform grid through the end knots, relative to
/// the axis span, for the axis to take the O(1) lookup.
pub const UNIFORM_TOLERANCE: f64 = 1e-12;

/// Where a coordinate falls on an [`Axis`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Located {
    /// Index of the cell (interval between knots `cell` and `cell + 1`).
    pub cell: usize,
    /// Local coordinate `x − knots[cell]` [unit of the axis] of the (clamped) coordinate;
    /// NaN for a NaN coordinate.
    pub t: f64,
    /// Whether the coordinate was outside `[first, last]` knot (and clamped to the nearer
    /// end) or NaN.
    pub clamped: bool,
}

/// Strictly increasing finite knots (at least 2) of one grid axis [any unit].
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    knots: Vec<f64>,
    /// First and last knot, and the index of the last cell (copies kept beside the
    /// lookup's other data).
    first: f64,
    end: f64,
    last_cell: usize,
    /// `1 / spacing` if the knots are uniform to [`UNIFORM_TOLERANCE`], else 0.
    inv_spacing: f64,
}

impl Axis {
    /// Validates `knots` [`unit`]: all finite, strictly increasing, at least 2. Errors name
    /// `{name}[i]` (or `{name}` for too few knots).
    pub fn new(name: &str, unit: &str, knots: &[f64]) -> Result<Self> {
        if knots.len() < 2 {
            return Err(MaglevError::parameter(
                name,
                format!("{} knots", knots.len()),
                "at least 2 knots (2: linear, 3: quadratic, >= 4: not-a-knot cubic)",
            ));
        }
        if knots.len() > u32::MAX as usize {
            return Err(MaglevError::parameter(
                name,
                format!("{} knots", knots.len()),
                format!("at most {} knots", u32::MAX),
            ));
        }
        for (i, &k) in knots.iter().enumerate() {
            if !k.is_finite() {
                return Err(MaglevError::parameter(
                    format!("{name}[{i}]"),
                    k,
                    format!("finite ({unit})"),
                ));
            }
            if i > 0 && k <= knots[i - 1] {
                return Err(MaglevError::parameter(
                    format!("{name}[{i}]"),
                    k,
                    format!(
                        "> {name}[{}] = {} {unit} (strictly increasing)",
                        i - 1,
                        knots[i - 1]
                    ),
                ));
            }
        }
        let n = knots.len();
        let (first, last) = (knots[0], knots[n - 1]);
        let span = last - first;
        let spacing = span / (n - 1) as f64;
        let uniform = span.is_finite()
            && knots.iter().enumerate().all(|(i, &k)| {
                (k - (first + i as f64 * spacing)).abs() <= UNIFORM_TOLERANCE * span
            });
        Ok(Self {
            knots: knots.to_vec(),
            first,
            end: last,
            last_cell: n - 2,
            inv_spacing: if uniform { 1.0 / spacing } else { 0.0 },
        })
    }

    /// The knots.
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// Number of knots (≥ 2).
    pub fn len(&self) -> usize {
        self.knots.len()
    }

    /// Always false (an axis has at least 2 knots); for API completeness.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Number of cells (knots − 1).
    #[inline(always)]
    pub fn cells(&self) -> usize {
        self.last_cell + 1
    }

    /// `(first, last)` knot.
    pub fn range(&self) -> (f64, f64) {
        (self.first, self.end)
    }

    /// Whether the knots are uniform (O(1) lookup) rather than searched (O(log n)).
    pub fn is_uniform(&self) -> bool {
        self.inv_spacing > 0.0
    }

    /// The cell of `x` and the local coordinate in it. A coordinate outside the knots is
    /// clamped to the nearer end knot (`clamped` set); a NaN coordinate sets `clamped`,
    /// lands in cell 0 and keeps `t` NaN. At a knot the cell to its right is taken (the
    /// last knot belongs to the last cell); on a uniform axis the O(1) index may be the
    /// neighbour within rounding of a knot, which the C2 continuity makes immaterial.
    #[inline(always)]
    pub fn locate(&self, x: f64) -> Located {
        let (first, end, last) = (self.first, self.end, self.last_cell);
        // Not `f64::clamp` (which checks its bounds); NaN falls through unchanged.
        let inside = x >= first && x <= end;
        let xc = if x < first {
            first
        } else if x > end {
            end
        } else {
            x
        };
        let cell = if self.inv_spacing > 0.0 {
            // (xc − first)·inv ∈ [0, last + 1] here; the cast saturates (NaN → 0; to u32,
            // cheaper than to u64, and axes have fewer knots, see `new`), `min` keeps the
            // end knot in the last cell.
            (((xc - first) * self.inv_spacing) as u32 as usize).min(last)
        } else {
            self.knots[1..=last].partition_point(|&k| k <= xc)
        };
        let t = xc - self.knots[cell];
        Located {
            cell,
            // A coordinate a hair off a knot (a current decaying towards a knot at 0 A)
            // would make t³ subnormal, and subnormal arithmetic is ~100× slower; below
            // TINY_OFFSET the offset is exactly 0, which changes the value by less than
            // any physical resolution.
            t: if t.abs() < TINY_OFFSET { 0.0 } else { t },
            clamped: !inside,
        }
    }
}

/// Offsets from a knot [axis unit] below which [`Axis::locate`] returns `t = 0`: their cube
/// would be subnormal (< 2.2e-308).
pub const TINY_OFFSET: f64 = 1e-100;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offsets_a_hair_off_a_knot_are_zero_not_subnormal() {
        let axis = Axis::new("current", "A", &[-1.0, 0.0, 1.0, 2.0]).unwrap();
        for x in [1e-103, 1e-200, -0.0, 0.0] {
            let l = axis.locate(x);
            assert_eq!((l.cell, l.t), (1, 0.0), "x = {x:e}");
        }
        let l = axis.locate(1e-90);
        assert_eq!(l.t, 1e-90);
        assert!(!(l.t * l.t * l.t).is_subnormal());
    }

    #[test]
    fn lookup_uniform_and_searched() {
        let uniform = Axis::new("u", "m", &[0.0, 0.5, 1.0, 1.5]).unwrap();
        let searched = Axis::new("s", "m", &[0.0, 0.2, 1.0, 1.5]).unwrap();
        assert!(uniform.is_uniform() && !searched.is_uniform());
        for axis in [&uniform, &searched] {
            let k = axis.knots().to_vec();
            for (i, &ki) in k.iter().enumerate().take(3) {
                let l = axis.locate(ki + 1e-3);
                assert_eq!((l.cell, l.clamped), (i, false));
                assert!((l.t - 1e-3).abs() < 1e-15);
            }
            let end = axis.locate(1.5);
            assert_eq!((end.cell, end.t, end.clamped), (2, 0.5, false));
            let below = axis.locate(-7.0);
            assert_eq!((below.cell, below.t, below.clamped), (0, 0.0, true));
            let above = axis.locate(f64::INFINITY);
            assert_eq!((above.cell, above.t, above.clamped), (2, 1.5 - k[2], true));
            let nan = axis.locate(f64::NAN);
            assert!(nan.clamped && nan.cell == 0 && nan.t.is_nan());
        }
    }

    #[test]
    fn invalid_knots_are_named() {
        let e = Axis::new("g", "m", &[0.0, 1.0, 1.0])
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("g[2] = ") && e.contains("strictly increasing"),
            "{e}"
        );
        let e = Axis::new("g", "m", &[0.0, f64::NAN])
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("g[1] = ") && e.contains("finite"), "{e}");
        let e = Axis::new("g", "m", &[0.0]).unwrap_err().to_string();
        assert!(e.starts_with("g") && e.contains("at least 2"), "{e}");
        // A span that overflows is searched, not uniform.
        assert!(!Axis::new("g", "m", &[-f64::MAX, 0.0, f64::MAX])
            .unwrap()
            .is_uniform());
    }
}
