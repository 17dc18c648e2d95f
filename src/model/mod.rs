//! The immutable model: bodies, rails, magnets and stops, validated from a [`ModelSpec`].

mod build;
mod guideway;
mod parts;
pub mod spec;

pub use parts::force_law as law_from_spec;
pub use spec::ModelSpec;

use crate::error::{MaglevError, Result};
use crate::guideway::{Rail, Spans};
use crate::magnet::Magnet;
use crate::multibody::{ForceElement, GapStop, Marker, Tree};
use crate::state::{StateLayout, Workspace};

/// A validated model. It never changes during a run; all run-time scratch lives in a
/// [`Workspace`].
#[derive(Debug, Clone)]
pub struct Model {
    /// The body tree (joints, inertias, gravity).
    pub tree: Tree,
    /// Rails.
    pub rails: Vec<Rail>,
    /// Rows of flexible spans (shared with the rails that lie on them).
    pub spans: Vec<std::sync::Arc<Spans>>,
    /// Magnets.
    pub magnets: Vec<Magnet>,
    /// Gap stops.
    pub stops: Vec<GapStop>,
    /// Markers.
    pub markers: Vec<Marker>,
    /// Force elements between markers.
    pub elements: Vec<ForceElement>,
    /// Layout of the flat state vector.
    pub layout: StateLayout,
    initial_state: Vec<f64>,
    breakpoints: Vec<f64>,
    sample_periods: Vec<f64>,
}

impl Model {
    /// Validates a spec and builds the model.
    pub fn from_spec(spec: &ModelSpec) -> Result<Self> {
        build::build(spec)
    }

    /// Parses a JSON spec (as written by the Python builder) and builds the model.
    pub fn from_json(json: &str) -> Result<Self> {
        let spec: ModelSpec = serde_json::from_str(json).map_err(|e| spec_error(json, &e))?;
        Self::from_spec(&spec)
    }

    /// Length of the state vector.
    pub fn n_state(&self) -> usize {
        self.layout.n_state()
    }

    /// The initial state from the spec.
    pub fn initial_state(&self) -> &[f64] {
        &self.initial_state
    }

    /// Times [s] at which some input switches or kinks (controllers, references), sorted.
    pub fn breakpoints(&self) -> &[f64] {
        &self.breakpoints
    }

    /// The distinct sample periods [s] of the model's sampled controllers, ascending (empty:
    /// none). Every multiple of each is a sample instant the integrators land on.
    pub fn sample_periods(&self) -> &[f64] {
        &self.sample_periods
    }

    /// The first sample instant strictly after `t` [s], or `+∞` without sampled parts.
    pub fn next_sample_after(&self, t: f64) -> f64 {
        self.sample_periods
            .iter()
            .map(|&period| crate::control::sampling::next_instant(period, t))
            .fold(f64::INFINITY, f64::min)
    }

    /// A workspace sized for this model.
    pub fn workspace(&self) -> Workspace {
        Workspace::new(self)
    }

    /// Checks a user-supplied state vector: length and finiteness.
    pub fn check_state(&self, name: &str, y: &[f64]) -> Result<()> {
        if y.len() != self.n_state() {
            return Err(MaglevError::parameter(
                name,
                format!("a vector of length {}", y.len()),
                format!("of length {}", self.n_state()),
            ));
        }
        if let Some(k) = y.iter().position(|v| !v.is_finite()) {
            return Err(MaglevError::parameter(
                format!("{name}[{k}] ({})", self.layout.names[k]),
                y[k],
                "finite",
            ));
        }
        Ok(())
    }
}

/// A JSON reader's error with the text around it: a `NaN` or `Infinity` (not JSON numbers)
/// is named as a non-finite value, so the message says which field held it.
fn spec_error(json: &str, e: &serde_json::Error) -> MaglevError {
    let line = json.lines().nth(e.line().saturating_sub(1)).unwrap_or("");
    let at = e.column().saturating_sub(1).min(line.len());
    let start = line[..at]
        .char_indices()
        .rev()
        .nth(60)
        .map_or(0, |(i, _)| i);
    let end = line[at..]
        .char_indices()
        .nth(20)
        .map_or(line.len(), |(i, _)| at + i);
    let context = &line[start..end];
    let rest = &line[at..];
    let non_finite = ["NaN", "Infinity", "-Infinity", "inf", "nan"]
        .iter()
        .any(|t| rest.starts_with(t));
    let field = line[..at]
        .rfind("\":")
        .and_then(|q| line[..q].rfind('"').map(|o| &line[o + 1..q]));
    let what = match (non_finite, field) {
        (true, Some(f)) => format!(
            "field \"{f}\" is not finite (got {})",
            &rest[..rest.find([',', '}', ']']).unwrap_or(rest.len())]
        ),
        (true, None) => "a value is not finite".to_string(),
        (false, _) => e.to_string(),
    };
    MaglevError::Spec(format!("{what}, near `…{context}…`"))
}
