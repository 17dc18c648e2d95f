//! `maglev` core: dynamic simulation of magnetically levitated vehicles and conveyors.
//!
//! The crate is pure Rust; the pyo3 binding lives in [`python`] behind the `python`
//! feature, so `cargo test` and `cargo bench` run without Python.
//!
//! Layout (see `docs/architecture.md`):
//! - [`model`]: the immutable model, built once from a [`model::ModelSpec`] and validated;
//! - [`state`]: the flat state vector layout and the per-run [`state::Workspace`];
//! - [`multibody`]: rigid bodies in joint coordinates (articulated-body algorithm), stops;
//! - [`magnet`]: the magnet chain: gap sensor, force laws and tables, coils;
//! - [`control`]: gap controllers and reference trajectories;
//! - [`guideway`]: rails, profiles, alignment and track frames;
//! - [`spline`]: not-a-knot cubic splines, bicubic and tricubic surfaces;
//! - [`integrate`]: fixed-step RK4 and adaptive Dormand–Prince 5(4) with dense output;
//! - [`system`]: the assembled equations of motion; [`simulate`]: the time loop, its
//!   events, run status and diagnostics, and RK4's step check.

pub mod control;
pub mod error;
pub mod guideway;
pub mod integrate;
pub mod magnet;
pub mod model;
pub mod multibody;
pub mod simulate;
pub mod spline;
pub mod state;
pub mod system;

#[cfg(feature = "python")]
mod python;

pub use error::MaglevError;
pub use model::{Model, ModelSpec};
pub use simulate::{simulate, IntegrationParameters, Method, SimOutput};
