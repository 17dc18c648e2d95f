//! The `Alignment` class: a guideway alignment compiled by the core, evaluated on arrays
//! of track coordinates (for plots, checks and the Python tools).

use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::errors::run_detached;
use crate::error::MaglevError;
use crate::guideway::alignment::{track_frame_of, AlignmentPoint};
use crate::guideway::Alignment;
use crate::model::spec::GuidewaySpec;

/// A validated guideway alignment (see `maglev.guideway.alignment`).
#[pyclass(name = "Alignment", module = "maglev._maglev", frozen)]
pub(super) struct PyAlignment {
    inner: Alignment,
}

/// The points at `s`, or an error naming the first coordinate off the alignment.
fn points(alignment: &Alignment, s: &[f64]) -> Result<Vec<AlignmentPoint>, MaglevError> {
    s.iter()
        .enumerate()
        .map(|(k, &value)| {
            alignment.evaluate(value).ok_or_else(|| {
                MaglevError::parameter(
                    format!("s[{k}]"),
                    value,
                    format!("within the alignment, [0, {}] m", alignment.length()),
                )
            })
        })
        .collect()
}

#[pymethods]
impl PyAlignment {
    /// Builds an alignment from the JSON of a model spec's `guideway` object.
    #[staticmethod]
    fn from_json(py: Python<'_>, spec: String) -> PyResult<Self> {
        let inner = run_detached(py, move || {
            let spec: GuidewaySpec =
                serde_json::from_str(&spec).map_err(|e| MaglevError::Spec(e.to_string()))?;
            let [x, y] = spec.start_position;
            Alignment::new(spec.sections, (x, y), spec.start_heading)
        })?;
        Ok(Self { inner })
    }

    /// Total length [m].
    #[getter]
    fn length(&self) -> f64 {
        self.inner.length()
    }

    /// Track coordinate of each section start [m].
    #[getter]
    fn section_starts(&self) -> Vec<f64> {
        self.inner.section_starts().to_vec()
    }

    /// Position, heading, curvature and cant (and their rates) at each `s` [m].
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        s: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let s = s.as_slice()?.to_vec();
        let points = run_detached(py, || points(&self.inner, &s))?;
        let d = PyDict::new(py);
        let column = |f: fn(&AlignmentPoint) -> f64| -> Bound<'py, PyArray1<f64>> {
            points.iter().map(f).collect::<Vec<_>>().into_pyarray(py)
        };
        d.set_item("x", column(|p| p.position.x))?;
        d.set_item("y", column(|p| p.position.y))?;
        d.set_item("heading", column(|p| p.heading))?;
        d.set_item("curvature", column(|p| p.curvature))?;
        d.set_item("curvature_rate", column(|p| p.curvature_rate))?;
        d.set_item("cant", column(|p| p.cant))?;
        d.set_item("cant_rate", column(|p| p.cant_rate))?;
        Ok(d)
    }

    /// Track-frame origins (n, 3) [m] and rotations (n, 3, 3), track → world, at each `s` [m].
    #[allow(clippy::type_complexity)]
    fn track_frame<'py>(
        &self,
        py: Python<'py>,
        s: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray3<f64>>)> {
        let s = s.as_slice()?.to_vec();
        let points = run_detached(py, || points(&self.inner, &s))?;
        let n = points.len();
        let mut origins = Vec::with_capacity(3 * n);
        let mut rotations = Vec::with_capacity(9 * n);
        for p in &points {
            let (origin, rotation) = track_frame_of(p);
            origins.extend(origin.iter());
            for row in 0..3 {
                for col in 0..3 {
                    rotations.push(rotation[(row, col)]);
                }
            }
        }
        Ok((
            origins.into_pyarray(py).reshape([n, 3])?,
            rotations.into_pyarray(py).reshape([n, 3, 3])?,
        ))
    }
}
