//! The core's force laws seen from Python: a built law (analytic or table) evaluated on
//! arrays, so that the Python layer never re-implements a law.

use numpy::{IntoPyArray, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::errors::{run_detached, to_pyerr};
use crate::error::MaglevError;
use crate::magnet::law::{ForceLaw, ForceLawSpec, LawSample};
use crate::model::law_from_spec;

/// Reads one quantity of a sample.
type Field = fn(&LawSample) -> f64;

/// A force law built by the core from its JSON spec (`{"type": "empm" | "linear" |
/// "table", …}`), evaluated on arrays.
#[pyclass(name = "ForceLawCore", module = "maglev._maglev", frozen)]
pub(super) struct PyForceLaw {
    inner: ForceLaw,
}

#[pymethods]
impl PyForceLaw {
    #[new]
    fn new(py: Python<'_>, spec: String) -> PyResult<Self> {
        let inner = run_detached(py, move || {
            let spec: ForceLawSpec =
                serde_json::from_str(&spec).map_err(|e| MaglevError::Spec(e.to_string()))?;
            law_from_spec("law", &spec)
        })?;
        Ok(Self { inner })
    }

    /// Lift, guidance, flux linkage and their partials at equal-length arrays of current
    /// [A], gap [m] and lateral offset [m]; a dict of arrays (and `clamped`, the bit mask
    /// of table axes clamped: 1 current, 2 gap, 4 lateral).
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        current: PyReadonlyArray1<'py, f64>,
        gap: PyReadonlyArray1<'py, f64>,
        lateral: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (i, c, y) = (current.as_slice()?, gap.as_slice()?, lateral.as_slice()?);
        if i.len() != c.len() || i.len() != y.len() {
            return Err(to_pyerr(MaglevError::parameter(
                "current, gap, lateral",
                format!("lengths {}, {}, {}", i.len(), c.len(), y.len()),
                "arrays of equal length",
            )));
        }
        let samples: Vec<LawSample> = i
            .iter()
            .zip(c)
            .zip(y)
            .map(|((&i, &c), &y)| self.inner.evaluate(i, c, y))
            .collect();
        let d = PyDict::new(py);
        let fields: [(&str, Field); 12] = [
            ("lift", |s| s.lift),
            ("lift_d_current", |s| s.lift_d_current),
            ("lift_d_gap", |s| s.lift_d_gap),
            ("lift_d_lateral", |s| s.lift_d_lateral),
            ("guidance", |s| s.guidance),
            ("guidance_d_current", |s| s.guidance_d_current),
            ("guidance_d_gap", |s| s.guidance_d_gap),
            ("guidance_d_lateral", |s| s.guidance_d_lateral),
            ("flux_linkage", |s| s.flux),
            ("flux_linkage_d_current", |s| s.flux_d_current),
            ("flux_linkage_d_gap", |s| s.flux_d_gap),
            ("flux_linkage_d_lateral", |s| s.flux_d_lateral),
        ];
        for (name, get) in fields {
            let v: Vec<f64> = samples.iter().map(get).collect();
            d.set_item(name, v.into_pyarray(py))?;
        }
        let clamped: Vec<u8> = samples.iter().map(|s| s.clamped).collect();
        d.set_item("clamped", clamped.into_pyarray(py))?;
        Ok(d)
    }

    /// Current [A] giving `force` [N] at `gap` [m] (no lateral offset), or None.
    fn equilibrium_current(&self, force: f64, gap: f64) -> Option<f64> {
        self.inner.equilibrium_current(force, gap)
    }

    /// Whether the law has a flux linkage (a voltage coil needs one).
    #[getter]
    fn has_flux(&self) -> bool {
        self.inner.has_flux()
    }

    /// Whether the law depends on the lateral offset.
    #[getter]
    fn has_lateral(&self) -> bool {
        self.inner.has_lateral()
    }
}
