//! [`Tricubic`]: the tensor-product not-a-knot cubic spline `f(x, y, z)` on a
//! rectilinear grid, 64 power-basis coefficients per cell.

use super::cubic::along_axis;
use super::{along, check_values, horner, Axis, SurfaceSample3};
use crate::error::Result;

/// The 64 coefficients of one cell, `c[16 c + 4 b + a]` of `tx^a ty^b tz^c`, aligned to a
/// cache line. The z power is outermost so that the first Horner stage runs over 16
/// contiguous lanes, the y power next for the second stage over 4.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C, align(64))]
struct Coefficients([f64; 64]);

/// A located point of a [`Tricubic`]'s grid (see [`Tricubic::locate`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell3 {
    /// Cell index, `(i (n_y − 1) + j)(n_z − 1) + k`.
    pub index: usize,
    /// Local coordinates `(x − x_i, y − y_j, z − z_k)` of the clamped point [units of the
    /// axes].
    pub t: [f64; 3],
    /// Whether x, y, z were clamped (or NaN).
    pub clamped: [bool; 3],
}

/// Tensor-product not-a-knot cubic spline `f(x, y, z)` through values on a rectilinear
/// grid (see the [module docs](super) for the interpolant and the out-of-range policy).
#[derive(Debug, Clone, PartialEq)]
pub struct Tricubic {
    x: Axis,
    y: Axis,
    z: Axis,
    cells: Vec<Coefficients>,
}

impl Tricubic {
    /// The surface through `values[(i·n_y + j)·n_z + k] = f(x[i], y[j], z[k])` (C order of
    /// shape `(n_x, n_y, n_z)`); knots strictly increasing and finite, at least 2 per axis,
    /// values finite. Errors name `x[i]`, `y[j]`, `z[k]`, `values[m]`.
    pub fn new(x: &[f64], y: &[f64], z: &[f64], values: &[f64]) -> Result<Self> {
        Self::from_axes(
            Axis::new("x", "unit of x", x)?,
            Axis::new("y", "unit of y", y)?,
            Axis::new("z", "unit of z", z)?,
            "values",
            "unit of values",
            values,
        )
    }

    /// As [`Tricubic::new`] on validated axes; `name` and `unit` label the values in
    /// errors.
    pub fn from_axes(
        x: Axis,
        y: Axis,
        z: Axis,
        name: &str,
        unit: &str,
        values: &[f64],
    ) -> Result<Self> {
        let (nx, ny, nz) = (x.len(), y.len(), z.len());
        check_values(
            name,
            unit,
            values,
            nx * ny * nz,
            &format!("{nx} × {ny} × {nz}"),
        )?;
        let (cx, cy, cz) = (nx - 1, ny - 1, nz - 1);
        let sx = along_axis(x.knots(), values, 1, ny * nz); // (cx, 4, ny, nz)
        let sy = along_axis(y.knots(), &sx, cx * 4, nz); // (cx, 4, cy, 4, nz)
        let s = along_axis(z.knots(), &sy, cx * 4 * cy * 4, 1); // (cx, 4, cy, 4, cz, 4)
        let mut cells = vec![Coefficients([0.0; 64]); cx * cy * cz];
        for i in 0..cx {
            for a in 0..4 {
                for j in 0..cy {
                    for b in 0..4 {
                        for k in 0..cz {
                            for c in 0..4 {
                                let from = ((((i * 4 + a) * cy + j) * 4 + b) * cz + k) * 4 + c;
                                cells[(i * cy + j) * cz + k].0[16 * c + 4 * b + a] = s[from];
                            }
                        }
                    }
                }
            }
        }
        Ok(Self { x, y, z, cells })
    }

    /// The x axis.
    pub fn x(&self) -> &Axis {
        &self.x
    }

    /// The y axis.
    pub fn y(&self) -> &Axis {
        &self.y
    }

    /// The z axis.
    pub fn z(&self) -> &Axis {
        &self.z
    }

    /// The cell of `(x, y, z)`, clamped to the grid.
    #[inline(always)]
    pub fn locate(&self, x: f64, y: f64, z: f64) -> Cell3 {
        let (lx, ly, lz) = (self.x.locate(x), self.y.locate(y), self.z.locate(z));
        Cell3 {
            index: (lx.cell * self.y.cells() + ly.cell) * self.z.cells() + lz.cell,
            t: [lx.t, ly.t, lz.t],
            clamped: [lx.clamped, ly.clamped, lz.clamped],
        }
    }

    /// Value and partials at a located point. `cell` must come from [`Tricubic::locate`]
    /// of a surface on the same grid (a surface on another grid may panic on the index).
    #[inline(always)]
    pub fn evaluate_cell(&self, cell: &Cell3) -> SurfaceSample3 {
        let c = &self.cells[cell.index].0;
        let [tx, ty, tz] = cell.t;
        // Stage z over the 16 (a, b) lanes.
        let mut r = [0.0; 16];
        let mut rz = [0.0; 16];
        for l in 0..16 {
            (r[l], rz[l]) = horner(c[l], c[16 + l], c[32 + l], c[48 + l], tz);
        }
        // Stage y over the 4 a lanes.
        let mut p = [0.0; 4];
        let mut py = [0.0; 4];
        let mut pz = [0.0; 4];
        for a in 0..4 {
            (p[a], py[a]) = horner(r[a], r[4 + a], r[8 + a], r[12 + a], ty);
            pz[a] = rz[a] + ty * (rz[4 + a] + ty * (rz[8 + a] + ty * rz[12 + a]));
        }
        // Stage x.
        let (value, d_dx) = horner(p[0], p[1], p[2], p[3], tx);
        let d_dy = py[0] + tx * (py[1] + tx * (py[2] + tx * py[3]));
        let d_dz = pz[0] + tx * (pz[1] + tx * (pz[2] + tx * pz[3]));
        SurfaceSample3 {
            value,
            d_dx: along(cell.clamped[0], d_dx),
            d_dy: along(cell.clamped[1], d_dy),
            d_dz: along(cell.clamped[2], d_dz),
            clamped: cell.clamped,
        }
    }

    /// Value and partials `∂/∂x, ∂/∂y, ∂/∂z` at `(x, y, z)`, clamped to the grid.
    #[inline]
    pub fn evaluate(&self, x: f64, y: f64, z: f64) -> SurfaceSample3 {
        self.evaluate_cell(&self.locate(x, y, z))
    }
}
