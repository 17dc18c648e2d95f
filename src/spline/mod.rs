//! Interpolating cubic splines: the 1-D not-a-knot solver ([`not_a_knot`], used by the
//! rail profiles) and tensor-product surfaces on rectilinear grids, [`Bicubic`] in two
//! and [`Tricubic`] in three variables (force tables, [`crate::magnet::table`]).
//!
//! # Interpolant
//! A surface is the tensor product of the 1-D not-a-knot cubic spline of each axis: it
//! passes through every grid value, is C2 in each variable (so forces and their partial
//! derivatives are continuous across cell boundaries), and reproduces exactly any tensor
//! product of cubics (`Σ c_abc x^a y^b z^c`, `a, b, c ≤ 3`). Grids are rectilinear with
//! strictly increasing, finite, possibly non-uniform knots per axis ([`Axis`]). An axis
//! needs at least 2 knots; with fewer than 4 its spline degenerates to the one polynomial
//! through its samples, as the not-a-knot conditions do: 3 knots a parabola, 2 a straight
//! line (so the surface is quadratic or linear along that axis, and still smooth).
//!
//! # Layout and cost
//! The power-basis coefficients of every cell are computed at construction (16 per cell
//! in 2-D, 64 in 3-D, each cell one cache-aligned block, cells stored contiguously). An
//! evaluation is one cell lookup per axis — O(1) on an axis uniform to 1e-12 of its span,
//! a binary search otherwise — and nested Horner sums giving the value and every first
//! partial derivative at once; it does not allocate.
//!
//! # Out of range
//! A coordinate outside its axis' knots is clamped to the nearer end knot and the axis is
//! flagged in the sample's `clamped`; the surface is never extrapolated. The value and the
//! partials along the other axes are those at the clamped point; the partial along a
//! clamped axis is 0 (the derivative of the clamped surface, which is constant beyond the
//! end). A coordinate exactly on an end knot is inside (not clamped; the one-sided
//! derivative of the end cell). A NaN coordinate flags its axis and propagates: the value
//! and all partials are NaN, so a NaN state is never hidden behind a finite force.

mod axis;
mod bicubic;
mod cubic;
mod tricubic;

pub use axis::{Axis, Located, UNIFORM_TOLERANCE};
pub use bicubic::{Bicubic, Cell2};
pub use cubic::{not_a_knot, value_slope};
pub use tricubic::{Cell3, Tricubic};

use crate::error::{MaglevError, Result};

/// Value and first partials of a [`Bicubic`] at a point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceSample2 {
    /// Interpolated value [unit of the values].
    pub value: f64,
    /// `∂value/∂x` [unit of the values per unit of x]; 0 if x was clamped.
    pub d_dx: f64,
    /// `∂value/∂y` [unit of the values per unit of y]; 0 if y was clamped.
    pub d_dy: f64,
    /// Whether x, y were outside the grid (or NaN) and clamped.
    pub clamped: [bool; 2],
}

/// Value and first partials of a [`Tricubic`] at a point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceSample3 {
    /// Interpolated value [unit of the values].
    pub value: f64,
    /// `∂value/∂x` [unit of the values per unit of x]; 0 if x was clamped.
    pub d_dx: f64,
    /// `∂value/∂y` [unit of the values per unit of y]; 0 if y was clamped.
    pub d_dy: f64,
    /// `∂value/∂z` [unit of the values per unit of z]; 0 if z was clamped.
    pub d_dz: f64,
    /// Whether x, y, z were outside the grid (or NaN) and clamped.
    pub clamped: [bool; 3],
}

/// The partial along an axis: 0 if the axis was clamped (NaN stays NaN; `+ 0.0` turns
/// the −0 of a negative slope into 0). Branch-free: the partials are finite otherwise.
#[inline(always)]
fn along(clamped: bool, d: f64) -> f64 {
    d * if clamped { 0.0 } else { 1.0 } + 0.0
}

/// Cubic `c0 + t c1 + t² c2 + t³ c3` and its derivative.
#[inline(always)]
fn horner(c0: f64, c1: f64, c2: f64, c3: f64, t: f64) -> (f64, f64) {
    (
        c0 + t * (c1 + t * (c2 + t * c3)),
        c1 + t * (2.0 * c2 + t * (3.0 * c3)),
    )
}

/// Checks that `values` [`unit`] has `expected` entries (`shape` in words for the message)
/// and that all are finite; errors name `{name}` or `{name}[i]`.
fn check_values(
    name: &str,
    unit: &str,
    values: &[f64],
    expected: usize,
    shape: &str,
) -> Result<()> {
    if values.len() != expected {
        return Err(MaglevError::parameter(
            name,
            format!("{} values", values.len()),
            format!("{shape} = {expected} values (C order)"),
        ));
    }
    if let Some((i, &v)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(MaglevError::parameter(
            format!("{name}[{i}]"),
            v,
            format!("finite ({unit})"),
        ));
    }
    Ok(())
}
