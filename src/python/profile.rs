//! The core's rail profile spline seen from Python, so that the Python layer evaluates
//! profiles with the implementation the time loop uses (no SciPy copy).

use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;

use super::errors::{run_detached, to_pyerr};
use crate::error::MaglevError;
use crate::guideway::Profile;

/// Values and slopes at each `s`.
type ValueSlope<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// A profile on the uniform grid `s_i = s0 + i·spacing` [m] (C2 not-a-knot spline),
/// exactly as a rail's `vertical_profile` or `lateral_profile` in a model.
#[pyclass(name = "ProfileCore", module = "maglev._maglev", frozen)]
pub(super) struct PyProfile {
    inner: Profile,
}

#[pymethods]
impl PyProfile {
    #[new]
    fn new(py: Python<'_>, s0: f64, spacing: f64, values: Vec<f64>) -> PyResult<Self> {
        let inner = run_detached(py, move || Profile::new(s0, spacing, values))?;
        Ok(Self { inner })
    }

    /// Value [m] and slope [m/m] at each `s` [m]; raises InvalidParameterError for an `s`
    /// outside the grid (a profile is never extrapolated).
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        s: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<ValueSlope<'py>> {
        let s = s.as_slice()?;
        let mut value = Vec::with_capacity(s.len());
        let mut slope = Vec::with_capacity(s.len());
        for &x in s {
            let (z, dz) = self.inner.value_slope(x).ok_or_else(|| {
                to_pyerr(MaglevError::parameter(
                    "s",
                    x,
                    format!(
                        "within the profile's grid [{}, {}] m",
                        self.inner.s_min(),
                        self.inner.s_max()
                    ),
                ))
            })?;
            value.push(z);
            slope.push(dz);
        }
        Ok((value.into_pyarray(py), slope.into_pyarray(py)))
    }
}
