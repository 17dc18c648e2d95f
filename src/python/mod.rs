//! The thin pyo3 layer: converts arguments and results, maps core errors onto the
//! `MaglevError` exception tree, and runs all core work with the GIL released.

mod alignment;
mod errors;
mod law;
mod profile;

use std::sync::Arc;

use numpy::{IntoPyArray, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::multibody::Joint;
use crate::simulate::{simulate_with, IntegrationParameters, Method, SimOutput};
use crate::Model;

use errors::run_detached;

/// A validated, immutable model (see `maglev.model` for the builder that writes its spec).
#[pyclass(name = "Model", module = "maglev._maglev", frozen)]
struct PyModel {
    inner: Arc<Model>,
    spec: String,
}

#[pymethods]
impl PyModel {
    /// Builds a model from its JSON spec.
    #[staticmethod]
    fn from_json(py: Python<'_>, spec: String) -> PyResult<Self> {
        let (model, spec) = run_detached(py, move || Model::from_json(&spec).map(|m| (m, spec)))?;
        Ok(Self {
            inner: Arc::new(model),
            spec,
        })
    }

    /// The JSON description the model was built from (`Model.from_json(spec)` rebuilds it).
    #[getter]
    fn spec(&self) -> &str {
        &self.spec
    }

    /// Pickles by the JSON description, so models go to worker processes.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let from_json = slf.get_type().getattr("from_json")?;
        Ok((from_json, (slf.get().spec.clone(),)))
    }

    /// Length of the state vector.
    #[getter]
    fn n_state(&self) -> usize {
        self.inner.n_state()
    }

    /// Name of every state entry.
    #[getter]
    fn state_names(&self) -> Vec<String> {
        self.inner.layout.names.clone()
    }

    /// Kind of every state entry (`length`, `angle`, `velocity`, `angular_velocity`,
    /// `current`, `flux_linkage`, `modal`, `held`, `other`).
    #[getter]
    fn state_kinds(&self) -> Vec<&'static str> {
        self.inner.layout.kinds.iter().map(|k| k.as_str()).collect()
    }

    /// Distinct sample periods [s] of the sampled controllers (empty: all continuous).
    #[getter]
    fn sample_periods(&self) -> Vec<f64> {
        self.inner.sample_periods().to_vec()
    }

    /// Body names in state order.
    #[getter]
    fn body_names(&self) -> Vec<String> {
        self.inner
            .tree
            .bodies
            .iter()
            .map(|b| b.name.clone())
            .collect()
    }

    /// Magnet names.
    #[getter]
    fn magnet_names(&self) -> Vec<String> {
        self.inner.magnets.iter().map(|m| m.name.clone()).collect()
    }

    /// Per magnet, its force table's provenance text, or None for an analytic law.
    #[getter]
    fn force_table_provenance(&self) -> Vec<Option<String>> {
        self.inner
            .magnets
            .iter()
            .map(|m| match &m.law {
                crate::magnet::ForceLaw::Table(t) => Some(t.provenance().to_string()),
                _ => None,
            })
            .collect()
    }

    /// Stop names.
    #[getter]
    fn stop_names(&self) -> Vec<String> {
        self.inner.stops.iter().map(|s| s.name.clone()).collect()
    }

    /// Marker names.
    #[getter]
    fn marker_names(&self) -> Vec<String> {
        self.inner.markers.iter().map(|m| m.name.clone()).collect()
    }

    /// Force element names.
    #[getter]
    fn element_names(&self) -> Vec<String> {
        self.inner.elements.iter().map(|e| e.name.clone()).collect()
    }

    /// One dict per body: `body`, `type`, `parent` (or None), `q_offset`, `nq`, `v_offset`,
    /// `nv` (offsets into the joint coordinates `q` and velocities `v` of the state).
    #[getter]
    fn joint_layout<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        let bodies = &self.inner.tree.bodies;
        for b in bodies {
            let d = PyDict::new(py);
            let kind = match b.joint {
                Joint::Free => "free",
                Joint::Fixed => "fixed",
                Joint::Prismatic { .. } => "prismatic",
                Joint::Revolute { .. } => "revolute",
                Joint::Track(_) => "track",
            };
            d.set_item("body", &b.name)?;
            d.set_item("type", kind)?;
            d.set_item("parent", b.parent.map(|p| bodies[p].name.clone()))?;
            d.set_item("q_offset", b.q_offset)?;
            d.set_item("nq", b.joint.nq())?;
            d.set_item("v_offset", b.v_offset)?;
            d.set_item("nv", b.joint.nv())?;
            list.append(d)?;
        }
        Ok(list)
    }

    /// Times [s] where inputs switch or kink.
    #[getter]
    fn breakpoints(&self) -> Vec<f64> {
        self.inner.breakpoints().to_vec()
    }

    /// The initial state vector.
    fn initial_state<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        self.inner.initial_state().to_vec().into_pyarray(py)
    }

    /// `ẏ = f(t, y)`; discrete modes (controller on/off) are decided at `mode_time`
    /// (default `t`); with `continuous_sampling` sampled controllers act on their live
    /// command instead of the held one.
    #[pyo3(signature = (t, y, mode_time=None, continuous_sampling=false))]
    fn derivative<'py>(
        &self,
        py: Python<'py>,
        t: f64,
        y: PyReadonlyArray1<'py, f64>,
        mode_time: Option<f64>,
        continuous_sampling: bool,
    ) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        let y = y.as_slice()?.to_vec();
        let model = Arc::clone(&self.inner);
        let rate = run_detached(py, move || {
            model.check_state("y", &y)?;
            let mut ws = model.workspace();
            ws.mode_time = mode_time.unwrap_or(t);
            ws.continuous_sampling = continuous_sampling;
            let mut rate = vec![0.0; y.len()];
            model.derivative_into(t, &y, &mut rate, &mut ws);
            Ok(rate)
        })?;
        Ok(rate.into_pyarray(py))
    }

    /// RK4's step bound from state `y` over `[0, t_end]`: `(dt_max [s], eigenvalue real
    /// and imaginary parts [1/s] of the fastest mode, time of its phase [s])`, or `None`.
    fn rk4_step_bound(
        &self,
        py: Python<'_>,
        y: PyReadonlyArray1<'_, f64>,
        t_end: f64,
    ) -> PyResult<Option<(f64, f64, f64, f64)>> {
        let y = y.as_slice()?.to_vec();
        let model = Arc::clone(&self.inner);
        run_detached(py, move || {
            model.check_state("y", &y)?;
            crate::error::check_positive("t_end", t_end, "s")?;
            Ok(
                crate::simulate::stability::rk4_step_bound(&model, &y, t_end)
                    .map(|b| (b.dt_max, b.fastest.re, b.fastest.im, b.time)),
            )
        })
    }

    /// Runs the model over `[0, t_end]` and returns a dict of NumPy arrays (see
    /// `maglev.result.Result.from_raw`).
    #[pyo3(signature = (*, t_end, dt, output_dt, method="rk4", rtol=1e-6, atol=1e-9,
                        max_step=0.01, max_steps=100_000_000, check_step=true, y0=None))]
    #[allow(clippy::too_many_arguments)]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        t_end: f64,
        dt: f64,
        output_dt: f64,
        method: &str,
        rtol: f64,
        atol: f64,
        max_step: f64,
        max_steps: u64,
        check_step: bool,
        y0: Option<PyReadonlyArray1<'py, f64>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let method: Method = method.parse().map_err(errors::to_pyerr)?;
        let params = IntegrationParameters {
            method,
            dt,
            t_end,
            output_dt,
            rtol,
            atol,
            max_step,
            max_steps,
            check_step,
            ..IntegrationParameters::default()
        };
        let y0 = y0.map(|a| a.as_slice().map(|s| s.to_vec())).transpose()?;
        let model = Arc::clone(&self.inner);
        let mut signal: Option<PyErr> = None;
        let (out, wall) = run_detached(py, || {
            let start = std::time::Instant::now();
            // Ctrl-C: the pending signal's exception (KeyboardInterrupt) ends the run.
            let mut interrupt = || match Python::attach(|py| py.check_signals()) {
                Ok(()) => false,
                Err(e) => {
                    signal = Some(e);
                    true
                }
            };
            let out = simulate_with(&model, &params, y0.as_deref(), &mut interrupt)?;
            Ok((out, start.elapsed().as_secs_f64()))
        })?;
        if let Some(e) = signal {
            return Err(e);
        }
        output_dict(py, &self.inner, out, wall)
    }
}

fn output_dict<'py>(
    py: Python<'py>,
    model: &Model,
    out: SimOutput,
    wall_time: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let n = out.n_samples();
    let (nm, ns, nb) = (
        model.magnets.len(),
        model.stops.len(),
        model.tree.bodies.len(),
    );
    let ne = model.elements.len();
    let d = PyDict::new(py);
    let put2 = |name: &str, v: Vec<f64>, w: usize| -> PyResult<()> {
        d.set_item(name, v.into_pyarray(py).reshape([n, w])?)
    };
    let put3 = |name: &str, v: Vec<f64>, w: usize| -> PyResult<()> {
        d.set_item(name, v.into_pyarray(py).reshape([n, nb, w])?)
    };
    d.set_item("t", out.t.into_pyarray(py))?;
    put2("state", out.state, model.n_state())?;
    put2("gap", out.gap, nm)?;
    put2("gap_rate", out.gap_rate, nm)?;
    put2("current", out.current, nm)?;
    put2("current_ref", out.current_ref, nm)?;
    put2("voltage", out.voltage, nm)?;
    put2("force", out.force, nm)?;
    put2("guidance_force", out.guidance_force, nm)?;
    put2("lateral", out.lateral, nm)?;
    put2("rail_deflection", out.rail_deflection, nm)?;
    put2("stop_force", out.stop_force, ns)?;
    d.set_item(
        "element_force",
        out.element_force.into_pyarray(py).reshape([n, ne, 3])?,
    )?;
    d.set_item(
        "element_moment",
        out.element_moment.into_pyarray(py).reshape([n, ne, 3])?,
    )?;
    put3("body_position", out.body_position, 3)?;
    put3("body_quaternion", out.body_quaternion, 4)?;
    put3("body_velocity", out.body_velocity, 3)?;
    put3("body_angular_velocity", out.body_angular_velocity, 3)?;
    put3("body_acceleration", out.body_acceleration, 3)?;
    put3(
        "body_angular_acceleration",
        out.body_angular_acceleration,
        3,
    )?;
    let events = PyList::empty(py);
    for e in &out.events {
        events.append((e.time, e.kind.as_str(), e.element.as_str()))?;
    }
    d.set_item("events", events)?;
    let status = &out.status;
    d.set_item(
        "status",
        (
            status.kind(),
            status.time,
            status.element.as_str(),
            status.message.as_str(),
        ),
    )?;
    let g = &out.diagnostics;
    let diagnostics = PyDict::new(py);
    diagnostics.set_item(
        "control_on_time",
        g.control_on_time.clone().into_pyarray(py),
    )?;
    diagnostics.set_item("saturated_time", g.saturated_time.clone().into_pyarray(py))?;
    diagnostics.set_item(
        "longest_saturation",
        g.longest_saturation.clone().into_pyarray(py),
    )?;
    diagnostics.set_item("landed_time", g.landed_time.clone().into_pyarray(py))?;
    diagnostics.set_item("never_lifted", g.never_lifted.clone())?;
    diagnostics.set_item(
        "max_penetration",
        g.max_penetration.clone().into_pyarray(py),
    )?;
    diagnostics.set_item("stop_travel", g.stop_travel.clone().into_pyarray(py))?;
    diagnostics.set_item(
        "contact_changes",
        g.contact_changes.clone().into_pyarray(py),
    )?;
    diagnostics.set_item("events_dropped", g.events_dropped)?;
    diagnostics.set_item("fastest_rate", g.fastest_rate)?;
    diagnostics.set_item("fastest_rate_time", g.fastest_rate_time)?;
    diagnostics.set_item("stable_step", g.stable_step)?;
    diagnostics.set_item("contact_time", g.contact_time)?;
    diagnostics.set_item("contact_element", g.contact_element.as_str())?;
    diagnostics.set_item("contact_stable_step", g.contact_stable_step)?;
    diagnostics.set_item("contact_rate", g.contact_rate)?;
    d.set_item("diagnostics", diagnostics)?;
    d.set_item("n_steps", out.n_steps)?;
    d.set_item("n_rejected", out.n_rejected)?;
    d.set_item("wall_time", wall_time)?;
    Ok(d)
}

/// The compiled core of `maglev`.
#[pymodule]
fn _maglev(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyModel>()?;
    m.add_class::<alignment::PyAlignment>()?;
    m.add_class::<law::PyForceLaw>()?;
    m.add_class::<profile::PyProfile>()?;
    errors::register(m)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
