//! [`Tricubic`]: the tensor-product not-a-knot cubic spline `f(x, y, z)` on a
//! rectilinear grid, 64 power-basis coefficients per cell.

use super::cubic::along_axis;
use super::{along, check_values, Axis, SurfaceSample3};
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
        let raw = self.evaluate_cell_edge_slopes(cell);
        SurfaceSample3 {
            d_dx: along(cell.clamped[0], raw.d_dx),
            d_dy: along(cell.clamped[1], raw.d_dy),
            d_dz: along(cell.clamped[2], raw.d_dz),
            ..raw
        }
    }

    /// [`Self::evaluate_cell`] with the partials along clamped axes taken at the edge
    /// instead of 0 (e.g. a coil's incremental inductance beyond the table's currents).
    #[inline(always)]
    pub fn evaluate_cell_edge_slopes(&self, cell: &Cell3) -> SurfaceSample3 {
        let c = &self.cells[cell.index].0;
        let [tx, ty, tz] = cell.t;
        // Each stage contracts one axis with the powers of its local coordinate (and
        // their derivatives) as independent products over contiguous lanes, not as a
        // serial Horner chain: stage z over the 16 (a, b) lanes, stage y over the 4 a
        // lanes, stage x scalar.
        let (z2, y2, x2) = (tz * tz, ty * ty, tx * tx);
        let (z3, dz2, dz3) = (z2 * tz, 2.0 * tz, 3.0 * z2);
        let mut r = [0.0; 16]; // Σ_c c_abc tz^c
        let mut rz = [0.0; 16]; // ∂/∂tz of it
        for l in 0..16 {
            let (c1, c2, c3) = (c[16 + l], c[32 + l], c[48 + l]);
            r[l] = c[l] + c1 * tz + c2 * z2 + c3 * z3;
            rz[l] = c1 + c2 * dz2 + c3 * dz3;
        }
        let (y3, dy2, dy3) = (y2 * ty, 2.0 * ty, 3.0 * y2);
        let mut q = [0.0; 4]; // Σ_bc c_abc ty^b tz^c
        let mut qy = [0.0; 4]; // ∂/∂ty of it
        let mut qz = [0.0; 4]; // ∂/∂tz of it
        for a in 0..4 {
            let (r1, r2, r3) = (r[4 + a], r[8 + a], r[12 + a]);
            q[a] = r[a] + r1 * ty + r2 * y2 + r3 * y3;
            qy[a] = r1 + r2 * dy2 + r3 * dy3;
            qz[a] = rz[a] + rz[4 + a] * ty + rz[8 + a] * y2 + rz[12 + a] * y3;
        }
        let (x3, dx2, dx3) = (x2 * tx, 2.0 * tx, 3.0 * x2);
        let value = q[0] + q[1] * tx + q[2] * x2 + q[3] * x3;
        let d_dx = q[1] + q[2] * dx2 + q[3] * dx3;
        let d_dy = qy[0] + qy[1] * tx + qy[2] * x2 + qy[3] * x3;
        let d_dz = qz[0] + qz[1] * tx + qz[2] * x2 + qz[3] * x3;
        SurfaceSample3 {
            value,
            d_dx,
            d_dy,
            d_dz,
            clamped: cell.clamped,
        }
    }

    /// The value alone at a located point (see [`Tricubic::evaluate_cell`]).
    #[inline(always)]
    pub fn value_cell(&self, cell: &Cell3) -> f64 {
        let c = &self.cells[cell.index].0;
        let [tx, ty, tz] = cell.t;
        let (z2, y2, x2) = (tz * tz, ty * ty, tx * tx);
        let (z3, y3, x3) = (z2 * tz, y2 * ty, x2 * tx);
        let mut r = [0.0; 16];
        for (l, rl) in r.iter_mut().enumerate() {
            *rl = c[l] + c[16 + l] * tz + c[32 + l] * z2 + c[48 + l] * z3;
        }
        let mut q = [0.0; 4];
        for (a, qa) in q.iter_mut().enumerate() {
            *qa = r[a] + r[4 + a] * ty + r[8 + a] * y2 + r[12 + a] * y3;
        }
        q[0] + q[1] * tx + q[2] * x2 + q[3] * x3
    }

    /// Value and partials `∂/∂x, ∂/∂y, ∂/∂z` at `(x, y, z)`, clamped to the grid.
    #[inline]
    pub fn evaluate(&self, x: f64, y: f64, z: f64) -> SurfaceSample3 {
        self.evaluate_cell(&self.locate(x, y, z))
    }
}
