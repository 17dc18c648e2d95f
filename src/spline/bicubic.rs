//! [`Bicubic`]: the tensor-product not-a-knot cubic spline surface `f(x, y)` on a
//! rectilinear grid, 16 power-basis coefficients per cell.

use super::cubic::along_axis;
use super::{along, check_values, horner, Axis, SurfaceSample2};
use crate::error::Result;

/// The 16 coefficients of one cell, `c[4 b + a]` of `tx^a ty^b` (`tx = x − x_i`,
/// `ty = y − y_j`), aligned to a cache line.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C, align(64))]
struct Coefficients([f64; 16]);

/// A located point of a [`Bicubic`]'s grid (see [`Bicubic::locate`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell2 {
    /// Cell index, `i (n_y − 1) + j`.
    pub index: usize,
    /// Local coordinates `(x − x_i, y − y_j)` of the clamped point [units of x, y].
    pub t: [f64; 2],
    /// Whether x, y were clamped (or NaN).
    pub clamped: [bool; 2],
}

/// Tensor-product not-a-knot cubic spline `f(x, y)` through values on a rectilinear grid
/// (see the [module docs](super) for the interpolant and the out-of-range policy).
#[derive(Debug, Clone, PartialEq)]
pub struct Bicubic {
    x: Axis,
    y: Axis,
    cells: Vec<Coefficients>,
}

impl Bicubic {
    /// The surface through `values[i·n_y + j] = f(x[i], y[j])` (C order of shape
    /// `(n_x, n_y)`); knots strictly increasing and finite, at least 2 per axis, values
    /// finite. Errors name `x[i]`, `y[j]`, `values[k]`.
    pub fn new(x: &[f64], y: &[f64], values: &[f64]) -> Result<Self> {
        Self::from_axes(
            Axis::new("x", "unit of x", x)?,
            Axis::new("y", "unit of y", y)?,
            "values",
            "unit of values",
            values,
        )
    }

    /// As [`Bicubic::new`] on validated axes; `name` and `unit` label the values in errors.
    pub fn from_axes(x: Axis, y: Axis, name: &str, unit: &str, values: &[f64]) -> Result<Self> {
        let (nx, ny) = (x.len(), y.len());
        check_values(name, unit, values, nx * ny, &format!("{nx} × {ny}"))?;
        let sx = along_axis(x.knots(), values, 1, ny); // (nx−1, 4, ny)
        let s = along_axis(y.knots(), &sx, (nx - 1) * 4, 1); // (nx−1, 4, ny−1, 4)
        let (cx, cy) = (nx - 1, ny - 1);
        let mut cells = vec![Coefficients([0.0; 16]); cx * cy];
        for i in 0..cx {
            for a in 0..4 {
                for j in 0..cy {
                    for b in 0..4 {
                        cells[i * cy + j].0[4 * b + a] = s[((i * 4 + a) * cy + j) * 4 + b];
                    }
                }
            }
        }
        Ok(Self { x, y, cells })
    }

    /// The x axis.
    pub fn x(&self) -> &Axis {
        &self.x
    }

    /// The y axis.
    pub fn y(&self) -> &Axis {
        &self.y
    }

    /// The cell of `(x, y)`, clamped to the grid.
    #[inline(always)]
    pub fn locate(&self, x: f64, y: f64) -> Cell2 {
        let (lx, ly) = (self.x.locate(x), self.y.locate(y));
        Cell2 {
            index: lx.cell * self.y.cells() + ly.cell,
            t: [lx.t, ly.t],
            clamped: [lx.clamped, ly.clamped],
        }
    }

    /// Value and partials at a located point. `cell` must come from [`Bicubic::locate`]
    /// of a surface on the same grid (a surface on another grid may panic on the index).
    #[inline(always)]
    pub fn evaluate_cell(&self, cell: &Cell2) -> SurfaceSample2 {
        let raw = self.evaluate_cell_edge_slopes(cell);
        SurfaceSample2 {
            d_dx: along(cell.clamped[0], raw.d_dx),
            d_dy: along(cell.clamped[1], raw.d_dy),

            ..raw
        }
    }

    /// [`Self::evaluate_cell`] with the partials along clamped axes taken at the edge
    /// instead of 0 (e.g. a coil's incremental inductance beyond the table's currents).
    #[inline(always)]
    pub fn evaluate_cell_edge_slopes(&self, cell: &Cell2) -> SurfaceSample2 {
        let c = &self.cells[cell.index].0;
        let [tx, ty] = cell.t;
        let mut p = [0.0; 4]; // Σ_b c_ab ty^b
        let mut q = [0.0; 4]; // ∂/∂ty of it
        for a in 0..4 {
            (p[a], q[a]) = horner(c[a], c[4 + a], c[8 + a], c[12 + a], ty);
        }
        let (value, d_dx) = horner(p[0], p[1], p[2], p[3], tx);
        let d_dy = q[0] + tx * (q[1] + tx * (q[2] + tx * q[3]));
        SurfaceSample2 {
            value,
            d_dx,
            d_dy,
            clamped: cell.clamped,
        }
    }

    /// The value alone at a located point (see [`Bicubic::evaluate_cell`]).
    #[inline(always)]
    pub fn value_cell(&self, cell: &Cell2) -> f64 {
        let c = &self.cells[cell.index].0;
        let [tx, ty] = cell.t;
        let (y2, x2) = (ty * ty, tx * tx);
        let (y3, x3) = (y2 * ty, x2 * tx);
        let mut p = [0.0; 4];
        for (a, pa) in p.iter_mut().enumerate() {
            *pa = c[a] + c[4 + a] * ty + c[8 + a] * y2 + c[12 + a] * y3;
        }
        p[0] + p[1] * tx + p[2] * x2 + p[3] * x3
    }

    /// The surface along `y` at a fixed, located `x` (see [`Axis::locate`] on
    /// [`Bicubic::x`]) in the `y` cell `cell_y`: the coefficients of `f(x, y)` and of
    /// `∂f/∂x(x, y)` as cubics in `ty = y − y_j` (so that points sharing `x` and a cell cost
    /// one cubic each). Where `x` was clamped the `∂/∂x` cubic is the edge slope's.
    #[inline(always)]
    pub fn contract_x(&self, x: &super::Located, cell_y: usize) -> ([f64; 4], [f64; 4]) {
        let c = &self.cells[x.cell * self.y.cells() + cell_y].0;
        let tx = x.t;
        let (x2, x3) = (tx * tx, tx * tx * tx);
        let (dx2, dx3) = (2.0 * tx, 3.0 * x2);
        let mut value = [0.0; 4];
        let mut d_dx = [0.0; 4];
        for b in 0..4 {
            let (c0, c1, c2, c3) = (c[4 * b], c[4 * b + 1], c[4 * b + 2], c[4 * b + 3]);
            value[b] = c0 + c1 * tx + c2 * x2 + c3 * x3;
            d_dx[b] = c1 + c2 * dx2 + c3 * dx3;
        }
        (value, d_dx)
    }

    /// Value and partials `∂/∂x, ∂/∂y` at `(x, y)`, clamped to the grid.
    #[inline]
    pub fn evaluate(&self, x: f64, y: f64) -> SurfaceSample2 {
        self.evaluate_cell(&self.locate(x, y))
    }
}
