//! The `ForceTableCore` class: a force table validated and interpolated by the core
//! ([`crate::magnet::table::ForceTable`]), evaluated on arrays from Python.

use numpy::{IntoPyArray, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::errors::run_detached;
use crate::error::MaglevError;
use crate::magnet::table::{ForceTable, TableSample, TableSpec};

/// A force table built from the JSON of a `TableSpec` (`current`, `gap`, `lateral`, `lift`,
/// `guidance`, `flux_linkage`, `provenance`); errors name items under `table`.
#[pyclass(name = "ForceTableCore", module = "maglev._maglev", frozen)]
pub(super) struct PyForceTableCore {
    inner: ForceTable,
}

/// One output column of `evaluate`: its name and how to read it from a sample.
type Column = (&'static str, fn(&TableSample) -> f64);

/// The output columns of `evaluate`, in order.
const COLUMNS: [Column; 12] = [
    ("lift", |s| s.lift),
    ("d_lift_d_current", |s| s.d_lift_d_current),
    ("d_lift_d_gap", |s| s.d_lift_d_gap),
    ("d_lift_d_lateral", |s| s.d_lift_d_lateral),
    ("guidance", |s| s.guidance),
    ("d_guidance_d_current", |s| s.d_guidance_d_current),
    ("d_guidance_d_gap", |s| s.d_guidance_d_gap),
    ("d_guidance_d_lateral", |s| s.d_guidance_d_lateral),
    ("flux_linkage", |s| s.flux_linkage),
    ("d_flux_linkage_d_current", |s| s.d_flux_linkage_d_current),
    ("d_flux_linkage_d_gap", |s| s.d_flux_linkage_d_gap),
    ("d_flux_linkage_d_lateral", |s| s.d_flux_linkage_d_lateral),
];

/// A copy of a 1-D float array (any strides: broadcast views are fine).
fn column(a: &PyReadonlyArray1<'_, f64>) -> Vec<f64> {
    a.as_array().iter().copied().collect()
}

#[pymethods]
impl PyForceTableCore {
    /// Validates the table spec (JSON) and builds its spline surfaces.
    #[new]
    fn new(py: Python<'_>, spec_json: String) -> PyResult<Self> {
        let inner = run_detached(py, move || {
            let spec: TableSpec =
                serde_json::from_str(&spec_json).map_err(|e| MaglevError::Spec(e.to_string()))?;
            ForceTable::from_spec("table", &spec)
        })?;
        Ok(Self { inner })
    }

    /// Lift [N], guidance [N], flux linkage [Wb] and their partials with respect to
    /// current [A], gap [m] and lateral offset [m] at equal-length 1-D arrays `current`,
    /// `gap`, `lateral` (broadcast by the caller); a dict of 1-D arrays, with the boolean
    /// `out_of_range` (any coordinate outside the table: clamped to its edge).
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        current: PyReadonlyArray1<'py, f64>,
        gap: PyReadonlyArray1<'py, f64>,
        lateral: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (i, c, y) = (column(&current), column(&gap), column(&lateral));
        let table = &self.inner;
        let (values, out) = run_detached(py, move || {
            for (name, other) in [("gap", &c), ("lateral", &y)] {
                if other.len() != i.len() {
                    return Err(MaglevError::parameter(
                        name,
                        format!("{} values", other.len()),
                        format!("as many values as current ({})", i.len()),
                    ));
                }
            }
            let n = i.len();
            let mut values: Vec<Vec<f64>> = vec![Vec::with_capacity(n); COLUMNS.len()];
            let mut out = Vec::with_capacity(n);
            for k in 0..n {
                let s = table.evaluate(i[k], c[k], y[k]);
                for (v, (_, get)) in values.iter_mut().zip(COLUMNS) {
                    v.push(get(&s));
                }
                out.push(s.any_out_of_range());
            }
            Ok((values, out))
        })?;
        let d = PyDict::new(py);
        for ((name, _), v) in COLUMNS.iter().zip(values) {
            d.set_item(*name, v.into_pyarray(py))?;
        }
        d.set_item("out_of_range", out.into_pyarray(py))?;
        Ok(d)
    }

    /// The current [A] within the table at which the lift equals `force` [N] at `gap` [m]
    /// and `lateral` [m] (the smallest on a rising branch, see the core), or None.
    #[pyo3(signature = (force, gap, lateral=0.0))]
    fn equilibrium_current(
        &self,
        py: Python<'_>,
        force: f64,
        gap: f64,
        lateral: f64,
    ) -> PyResult<Option<f64>> {
        let table = &self.inner;
        run_detached(py, move || {
            Ok(table.equilibrium_current(force, gap, lateral))
        })
    }

    /// Where the table comes from.
    #[getter]
    fn provenance(&self) -> String {
        self.inner.provenance().to_string()
    }

    /// `(first, last)` current knot [A].
    #[getter]
    fn current_range(&self) -> (f64, f64) {
        self.inner.current_range()
    }

    /// `(first, last)` gap knot [m].
    #[getter]
    fn gap_range(&self) -> (f64, f64) {
        self.inner.gap_range()
    }

    /// `(first, last)` lateral knot [m] after mirroring, or None without a lateral axis.
    #[getter]
    fn lateral_range(&self) -> Option<(f64, f64)> {
        self.inner.lateral_range()
    }

    /// Whether the table depends on the lateral offset.
    #[getter]
    fn has_lateral(&self) -> bool {
        self.inner.has_lateral()
    }

    /// Whether the table has guidance.
    #[getter]
    fn has_guidance(&self) -> bool {
        self.inner.has_guidance()
    }

    /// Whether the table has flux linkage.
    #[getter]
    fn has_flux_linkage(&self) -> bool {
        self.inner.has_flux_linkage()
    }
}
