//! Validation of the guideway parts of a spec: the alignment, track joints, rails (straight
//! or following the alignment) and their profiles, and the times at which track frames
//! cross section joints.

use std::sync::Arc;

use nalgebra::{Matrix3, Vector3};

use super::spec::{GuidewaySpec, JointSpec, ProfileSpec, RailSpec, SpansSpec};
use crate::error::{check_finite, check_positive, MaglevError, Result};
use crate::guideway::spans::{MAX_SPANS, MAX_SPAN_MODES};
use crate::guideway::track::TrackMotion;
use crate::guideway::{Alignment, Profile, Rail, Spans, TrackPlacement};
use crate::multibody::{Joint, Tree};
use crate::state::StateAllocator;

/// The alignment of a guideway spec, with errors prefixed by `guideway.`.
pub(super) fn alignment(spec: &GuidewaySpec) -> Result<Arc<Alignment>> {
    let [x, y] = spec.start_position;
    Alignment::new(spec.sections.clone(), (x, y), spec.start_heading)
        .map(Arc::new)
        .map_err(|e| prefixed("guideway", e))
}

/// The rows of flexible spans of a guideway spec, checked against the alignment, their
/// modal states allocated in `states` and their modal forces placed one row after another.
pub(super) fn spans(
    spec: &GuidewaySpec,
    alignment: &Alignment,
    states: &mut StateAllocator,
) -> Result<Vec<Arc<Spans>>> {
    let mut rows: Vec<Arc<Spans>> = Vec::with_capacity(spec.spans.len());
    let mut force_offset = 0;
    for s in &spec.spans {
        let path = format!("guideway.spans[{}]", s.name);
        if s.name.is_empty() {
            return Err(MaglevError::model(path, "empty name"));
        }
        if rows.iter().any(|r| r.name == s.name) {
            return Err(MaglevError::model(path, "duplicate spans name"));
        }
        let mut row = checked_spans(&path, s, alignment)?;
        row.force_offset = force_offset;
        force_offset += row.n_forces();
        row.state_offset = states.allocate(row.states());
        rows.push(Arc::new(row));
    }
    Ok(rows)
}

fn checked_spans(path: &str, s: &SpansSpec, alignment: &Alignment) -> Result<Spans> {
    let first = check_finite(&format!("{path}.first_support"), s.first_support, "m")?;
    let length = check_positive(&format!("{path}.length"), s.length, "m")?;
    let stiffness = check_positive(
        &format!("{path}.bending_stiffness"),
        s.bending_stiffness,
        "N·m²",
    )?;
    let mass = check_positive(
        &format!("{path}.mass_per_length"),
        s.mass_per_length,
        "kg/m",
    )?;
    if !(0.0..1.0).contains(&s.damping_ratio) {
        return Err(MaglevError::parameter(
            format!("{path}.damping_ratio"),
            s.damping_ratio,
            "in [0, 1)",
        ));
    }
    if s.modes == 0 || s.modes > MAX_SPAN_MODES {
        return Err(MaglevError::parameter(
            format!("{path}.modes"),
            s.modes,
            format!("an integer in [1, {MAX_SPAN_MODES}]"),
        ));
    }
    if s.count == 0 || s.count > MAX_SPANS {
        return Err(MaglevError::parameter(
            format!("{path}.count"),
            s.count,
            format!("an integer in [1, {MAX_SPANS}]"),
        ));
    }
    let end = first + length * s.count as f64;
    let tolerance = 1e-9 * alignment.length().max(1.0);
    if first < -tolerance || first > alignment.length() {
        return Err(MaglevError::parameter(
            format!("{path}.first_support"),
            first,
            format!("in [0, {}] m (on the alignment)", alignment.length()),
        ));
    }
    if end > alignment.length() + tolerance {
        return Err(MaglevError::parameter(
            format!("{path}.count"),
            s.count,
            format!(
                "such that the spans (s from {first} to {end} m) lie on the alignment \
                 (s from 0 to {} m)",
                alignment.length()
            ),
        ));
    }
    Ok(Spans::new(
        s.name.clone(),
        (first, length, s.count),
        (stiffness, mass, s.damping_ratio),
        s.modes,
    ))
}

/// A track joint: its motion, checked against the alignment.
pub(super) fn track_joint(
    path: &str,
    j: &JointSpec,
    alignment: Option<&Arc<Alignment>>,
) -> Result<Joint> {
    let Some(alignment) = alignment else {
        return Err(MaglevError::model(
            path,
            "a track joint needs a `guideway` (the alignment it follows)",
        ));
    };
    if j.parent.is_some() {
        return Err(MaglevError::model(
            format!("{path}.parent"),
            "a track frame is a root: its parent must be the ground",
        ));
    }
    let s0 = check_finite(&format!("{path}.s0"), j.s0.unwrap_or(0.0), "m")?;
    if !alignment.contains(s0) {
        return Err(MaglevError::parameter(
            format!("{path}.s0"),
            s0,
            format!("within the alignment, [0, {}] m", alignment.length()),
        ));
    }
    Ok(Joint::Track(TrackMotion {
        s0,
        speed: check_finite(&format!("{path}.speed"), j.speed.unwrap_or(0.0), "m/s")?,
        acceleration: check_finite(
            &format!("{path}.acceleration"),
            j.acceleration.unwrap_or(0.0),
            "m/s²",
        )?,
    }))
}

/// Rejects track-joint fields on another joint type.
pub(super) fn no_track_fields(path: &str, j: &JointSpec) -> Result<()> {
    for (field, value) in [
        ("s0", j.s0),
        ("speed", j.speed),
        ("acceleration", j.acceleration),
    ] {
        if value.is_some() {
            return Err(MaglevError::model(
                format!("{path}.{field}"),
                "only a track joint has `s0`, `speed` and `acceleration`",
            ));
        }
    }
    Ok(())
}

/// A rail from its spec: straight (`origin`, `rotation` already checked; `body` resolved)
/// or following the alignment.
pub(super) fn rail(
    path: &str,
    r: &RailSpec,
    straight: (Vector3<f64>, Matrix3<f64>, Option<usize>),
    (alignment, spans): (Option<&Arc<Alignment>>, &[Arc<Spans>]),
) -> Result<Rail> {
    let mut rail = match &r.track {
        None => {
            if r.lateral_profile.is_some() {
                return Err(MaglevError::model(
                    format!("{path}.lateral_profile"),
                    "only a track rail (one with `track`) has a lateral profile",
                ));
            }
            let (origin, rotation, body) = straight;
            let rail = Rail::new(r.name.clone(), origin, rotation);
            match body {
                Some(b) => rail.on_body(b),
                None => rail,
            }
        }
        Some(t) => {
            let Some(alignment) = alignment else {
                return Err(MaglevError::model(
                    format!("{path}.track"),
                    "a track rail needs a `guideway` (the alignment it follows)",
                ));
            };
            if r.body.is_some() || r.origin != [0.0; 3] || r.orientation != [1.0, 0.0, 0.0, 0.0] {
                return Err(MaglevError::model(
                    path,
                    "a track rail is placed by `track` only: leave `origin`, `orientation` \
                     and `body` at their defaults",
                ));
            }
            let placement = TrackPlacement::new(
                check_finite(&format!("{path}.track.lateral"), t.lateral, "m")?,
                check_finite(&format!("{path}.track.height"), t.height, "m")?,
                check_finite(&format!("{path}.track.roll"), t.roll, "rad")?,
            );
            let reach = placement.lateral.abs() + placement.height.abs();
            let kappa = alignment.max_curvature();
            if kappa * reach >= 1.0 {
                let (field, value) = if placement.lateral.abs() >= placement.height.abs() {
                    ("lateral", placement.lateral)
                } else {
                    ("height", placement.height)
                };
                return Err(MaglevError::parameter(
                    format!("{path}.track.{field}"),
                    value,
                    format!(
                        "such that |lateral| + |height| ({reach} m) < the guideway's smallest \
                         curve radius, {} m (a rail that far out has no cross-section of \
                         its own there)",
                        1.0 / kappa
                    ),
                ));
            }
            let mut rail = Rail::on_track(r.name.clone(), placement, Arc::clone(alignment));
            if let Some(name) = &t.spans {
                let Some(row) = spans.iter().find(|s| &s.name == name) else {
                    return Err(MaglevError::model(
                        format!("{path}.track.spans"),
                        format!("no spans named {name:?} in guideway.spans"),
                    ));
                };
                rail.spans = Some(Arc::clone(row));
            }
            match &r.lateral_profile {
                Some(p) => rail.with_lateral_profile(profile(path, "lateral_profile", p)?),
                None => rail,
            }
        }
    };
    if let Some(p) = &r.vertical_profile {
        rail = rail.with_vertical_profile(profile(path, "vertical_profile", p)?);
    }
    Ok(rail)
}

fn profile(path: &str, field: &str, p: &ProfileSpec) -> Result<Profile> {
    Profile::new(p.s0, p.spacing, p.values.clone())
        .map_err(|e| prefixed(&format!("{path}.{field}"), e))
}

fn prefixed(prefix: &str, e: MaglevError) -> MaglevError {
    match e {
        MaglevError::InvalidParameter {
            name,
            value,
            allowed,
        } => MaglevError::InvalidParameter {
            name: format!("{prefix}.{name}"),
            value,
            allowed,
        },
        other => other,
    }
}

/// Times `t > 0` [s] at which a track frame crosses a section joint (its acceleration and
/// rotation rate may step there): breakpoints for the integrators.
pub(super) fn joint_crossings(tree: &Tree) -> Vec<f64> {
    let Some(alignment) = &tree.guideway else {
        return Vec::new();
    };
    let mut times = Vec::new();
    for b in &tree.bodies {
        let Joint::Track(motion) = b.joint else {
            continue;
        };
        for &start in &alignment.section_starts()[1..] {
            if let Some(t) = crossing_time(&motion, start) {
                times.push(t);
            }
        }
    }
    times
}

/// First time `t > 0` [s] with `s(t) = target` [m], if any.
fn crossing_time(motion: &TrackMotion, target: f64) -> Option<f64> {
    let (a, v, d) = (0.5 * motion.acceleration, motion.speed, motion.s0 - target);
    let roots = if a == 0.0 {
        if v == 0.0 {
            return None;
        }
        [-d / v, f64::NAN]
    } else {
        let disc = v * v - 4.0 * a * d;
        if disc < 0.0 {
            return None;
        }
        let q = -0.5 * (v + v.signum() * disc.sqrt());
        // Stable pair: q / a and d / q (q = 0 only when v = 0 and d = 0).
        [q / a, if q == 0.0 { f64::NAN } else { d / q }]
    };
    roots
        .into_iter()
        .filter(|t| t.is_finite() && *t > 0.0)
        .min_by(f64::total_cmp)
}
