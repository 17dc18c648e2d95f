//! Validation of a [`ModelSpec`] and construction of the [`Model`]: every rejection names
//! the element and the allowed range.

use std::collections::HashMap;
use std::sync::Arc;

use nalgebra::{Matrix3, SymmetricEigen, Vector3, Vector6};

use super::spec::{ElementSpec, JointSpec, JointType, ModelSpec};
use super::{guideway, parts, Model};
use crate::error::{check_finite, check_non_negative, check_positive, MaglevError, Result};
use crate::magnet::Magnet;
use crate::multibody::joint::unit_quaternion;
use crate::multibody::spatial::{rigid_inertia, Transform};
use crate::multibody::{Body, ElementKind, ForceElement, GapStop, Joint, Marker, Tree};
use crate::state::{StateAllocator, StateKind, StateLayout};

/// Most pole-face segments a magnet may have: each is a rail lookup in every evaluation.
pub const MAX_SEGMENTS: usize = 1000;

pub(super) fn build(spec: &ModelSpec) -> Result<Model> {
    let gravity = finite_vector("gravity", &spec.gravity, "m/s²")?;
    let alignment = spec
        .guideway
        .as_ref()
        .map(guideway::alignment)
        .transpose()?;
    let order = topological_order(spec)?;
    let index_of: HashMap<&str, usize> = order
        .iter()
        .enumerate()
        .map(|(k, &s)| (spec.bodies[s].name.as_str(), k))
        .collect();

    let mut bodies = Vec::with_capacity(order.len());
    let mut q0 = Vec::new();
    let mut v0 = Vec::new();
    for &s in &order {
        let b = &spec.bodies[s];
        let path = format!("bodies[{}]", b.name);
        let joint_path = format!("{path}.joint");
        let (joint, mass, inertia_com) = if b.joint.kind == JointType::Track {
            let joint = guideway::track_joint(&joint_path, &b.joint, alignment.as_ref())?;
            if b.mass != 0.0 || b.inertia != [[0.0; 3]; 3] {
                return Err(MaglevError::model(
                    path,
                    "a track frame is a moving reference frame, not a body: its mass and \
                     inertia must be 0",
                ));
            }
            if b.joint.position != [0.0; 3] || b.joint.orientation != [1.0, 0.0, 0.0, 0.0] {
                return Err(MaglevError::model(
                    joint_path,
                    "a track frame is placed by the alignment: leave `position` and \
                     `orientation` at their defaults",
                ));
            }
            (joint, 0.0, Matrix3::zeros())
        } else {
            guideway::no_track_fields(&joint_path, &b.joint)?;
            (
                joint(&joint_path, &b.joint)?,
                check_positive(&format!("{path}.mass"), b.mass, "kg")?,
                inertia_tensor(&format!("{path}.inertia"), &b.inertia)?,
            )
        };
        let com = finite_vector(&format!("{path}.com"), &b.com, "m")?;
        let (jq, jv) = joint_initial(&format!("{path}.joint"), &joint, &b.joint)?;
        q0.extend(jq);
        v0.extend(jv);
        let orientation = quaternion(&format!("{path}.joint.orientation"), &b.joint.orientation)?;
        let position = finite_vector(&format!("{path}.joint.position"), &b.joint.position, "m")?;
        bodies.push(Body {
            name: b.name.clone(),
            mass,
            com,
            inertia_com,
            inertia: rigid_inertia(mass, &com, &inertia_com),
            parent: b.joint.parent.as_deref().map(|p| index_of[p]),
            joint,
            tree: Transform::from_pose(&orientation, &position),
            q_offset: 0,
            v_offset: 0,
            is_leaf: true,
            tree_is_identity: false,
            tree_rotation_is_identity: false,
            pure_translation: false,
            absolute_velocity: false,
            leaf_u: Default::default(),
            leaf_articulated: Default::default(),
            leaf_d_inverse: Default::default(),
        });
    }
    let tree = match &alignment {
        Some(a) => Tree::new(bodies, gravity).with_guideway(Arc::clone(a)),
        None => Tree::new(bodies, gravity),
    };

    let (mut names, mut kinds) = state_names(&tree);
    let x_offset = tree.nq + tree.nv;
    let mut states = StateAllocator::new(x_offset);
    let spans = match (&spec.guideway, &alignment) {
        (Some(g), Some(a)) => guideway::spans(g, a, &mut states)?,
        _ => Vec::new(),
    };
    let mut rails = Vec::with_capacity(spec.rails.len());
    let mut rail_index = HashMap::new();
    for r in &spec.rails {
        let path = format!("rails[{}]", r.name);
        if rail_index.insert(r.name.as_str(), rails.len()).is_some() {
            return Err(MaglevError::model(path, "duplicate rail name"));
        }
        let origin = finite_vector(&format!("{path}.origin"), &r.origin, "m")?;
        let rotation = quaternion(&format!("{path}.orientation"), &r.orientation)?;
        let body = match &r.body {
            Some(b) => Some(lookup(&index_of, b, &format!("{path}.body"), "body")?),
            None => None,
        };
        let rail = guideway::rail(
            &path,
            r,
            (origin, rotation, body),
            (alignment.as_ref(), &spans),
        )?;
        rails.push(rail);
    }

    let mut magnets = Vec::with_capacity(spec.magnets.len());
    let mut tables = parts::TableCache::default();
    tables.check_shared(&spec.tables)?;
    let mut element_names: HashMap<String, ()> = HashMap::new();
    for m in &spec.magnets {
        let path = format!("magnets[{}]", m.name);
        if element_names.insert(m.name.clone(), ()).is_some() {
            return Err(MaglevError::model(path, "duplicate element name"));
        }
        let body = lookup(&index_of, &m.body, &format!("{path}.body"), "body")?;
        let rail = lookup(&rail_index, &m.rail, &format!("{path}.rail"), "rail")?;
        let centre = finite_vector(&format!("{path}.position"), &m.position, "m")?;
        let axis = unit_vector(&format!("{path}.axis"), &m.axis)?;
        let length = check_non_negative(&format!("{path}.length"), m.length, "m")?;
        if m.n_segments == 0 || m.n_segments > MAX_SEGMENTS {
            return Err(MaglevError::parameter(
                format!("{path}.n_segments"),
                m.n_segments,
                format!("an integer in [1, {MAX_SEGMENTS}] (segments per magnet)"),
            ));
        }
        let law = tables.force_law(&format!("{path}.law"), &m.law, &spec.tables)?;
        let coil = parts::coil(&path, m.driver.as_ref(), m.coil.as_ref())?;
        let controller = m
            .controller
            .as_ref()
            .map(|c| parts::controller(&format!("{path}.controller"), c))
            .transpose()?;
        parts::check_chain(&path, &law, &coil, controller.as_ref())?;
        let initial_current =
            check_finite(&format!("{path}.initial_current"), m.initial_current, "A")?;
        let coil_offset = states.allocate(coil.states(&m.name, initial_current));
        let controller_offset = states.allocate(
            controller
                .as_ref()
                .map(|c| c.states(&m.name))
                .unwrap_or_default(),
        );
        let (sensor_body, sensor_point) = match &m.sensor {
            Some(sensor) => (
                lookup(
                    &index_of,
                    &sensor.body,
                    &format!("{path}.sensor.body"),
                    "body",
                )?,
                finite_vector(&format!("{path}.sensor.position"), &sensor.position, "m")?,
            ),
            None => (body, centre),
        };
        if rails[rail].body == Some(body) {
            return Err(MaglevError::model(
                format!("{path}.rail"),
                "the rail is carried by the magnet's own body",
            ));
        }
        let lateral_law = law.has_lateral();
        let full_segments = coil.needs_flux() || lateral_law;
        magnets.push(Magnet {
            name: m.name.clone(),
            body,
            rail,
            centre,
            sensor_body,
            sensor_point,
            segment_points: Magnet::segment_centres(&centre, &axis, length, m.n_segments),
            law,
            segment_share: 1.0 / m.n_segments as f64,
            coil,
            controller,
            coil_offset,
            controller_offset,
            full_segments,
            lateral_law,
        });
    }
    let mut x0 = Vec::with_capacity(states.decls.len());
    for d in &states.decls {
        names.push(d.name.clone());
        kinds.push(d.kind);
        x0.push(d.initial);
    }

    let mut stops = Vec::with_capacity(spec.stops.len());
    for s in &spec.stops {
        let path = format!("stops[{}]", s.name);
        if element_names.insert(s.name.clone(), ()).is_some() {
            return Err(MaglevError::model(path, "duplicate element name"));
        }
        let landing_gap = match s.landing_gap {
            Some(g) => check_finite(&format!("{path}.landing_gap"), g, "m")?,
            None => f64::INFINITY,
        };
        let stuck_gap = match s.stuck_gap {
            Some(g) => check_finite(&format!("{path}.stuck_gap"), g, "m")?,
            None => f64::NEG_INFINITY,
        };
        if stuck_gap >= landing_gap {
            return Err(MaglevError::parameter(
                format!("{path}.stuck_gap"),
                stuck_gap,
                format!("< landing_gap = {landing_gap} m"),
            ));
        }
        stops.push(GapStop {
            name: s.name.clone(),
            body: lookup(&index_of, &s.body, &format!("{path}.body"), "body")?,
            rail: lookup(&rail_index, &s.rail, &format!("{path}.rail"), "rail")?,
            point: finite_vector(&format!("{path}.position"), &s.position, "m")?,
            landing_gap,
            stuck_gap,
            stiffness: check_positive(&format!("{path}.stiffness"), s.stiffness, "N/m")?,
            damping: check_non_negative(&format!("{path}.damping"), s.damping, "N·s/m")?,
            sensor_of: None,
        });
    }
    for stop in &mut stops {
        stop.sensor_of = magnets.iter().position(|m| {
            m.body == stop.body
                && m.sensor_body == m.body
                && m.rail == stop.rail
                && m.sensor_point == stop.point
        });
    }

    let mut markers = Vec::with_capacity(spec.markers.len());
    let mut marker_index = HashMap::new();
    for m in &spec.markers {
        let path = format!("markers[{}]", m.name);
        if marker_index
            .insert(m.name.as_str(), markers.len())
            .is_some()
        {
            return Err(MaglevError::model(path, "duplicate marker name"));
        }
        let body = m
            .body
            .as_deref()
            .map(|b| lookup(&index_of, b, &format!("{path}.body"), "body"))
            .transpose()?;
        let rotation = quaternion(&format!("{path}.orientation"), &m.orientation)?;
        markers.push(Marker {
            name: m.name.clone(),
            body,
            position: finite_vector(&format!("{path}.position"), &m.position, "m")?,
            rotation_is_identity: rotation == Matrix3::identity(),
            rotation,
        });
    }
    let mut elements = Vec::with_capacity(spec.elements.len());
    for e in &spec.elements {
        let element = element(e, &marker_index)?;
        if element_names.insert(element.name.clone(), ()).is_some() {
            return Err(MaglevError::model(
                format!("elements[{}]", element.name),
                "duplicate element name",
            ));
        }
        elements.push(element);
    }

    let mut breakpoints: Vec<f64> = magnets
        .iter()
        .filter_map(|m| m.controller.as_ref())
        .flat_map(|c| c.breakpoints().collect::<Vec<_>>())
        .collect();
    breakpoints.extend(guideway::joint_crossings(&tree));
    breakpoints.sort_by(f64::total_cmp);
    breakpoints.dedup();

    let sample_periods = parts::sample_periods(&magnets);
    let layout = StateLayout {
        nq: tree.nq,
        nv: tree.nv,
        nx: x0.len(),
        names,
        kinds,
    };
    // The spec gives velocities relative to the parent; bodies under a track frame carry
    // absolute ones.
    tree.absolute_velocities_inplace(0.0, &q0, &mut v0);
    let mut initial_state = q0;
    initial_state.extend(v0);
    initial_state.extend(x0);
    let model = Model {
        tree,
        rails,
        spans,
        magnets,
        stops,
        markers,
        elements,
        layout,
        initial_state,
        breakpoints,
        sample_periods,
    };
    check_initial_gaps(&model)?;
    Ok(model)
}

/// Body indices of the spec in an order with every parent before its children.
fn topological_order(spec: &ModelSpec) -> Result<Vec<usize>> {
    let mut by_name = HashMap::new();
    for (k, b) in spec.bodies.iter().enumerate() {
        if b.name.is_empty() {
            return Err(MaglevError::model(
                format!("bodies[{k}]"),
                "empty body name",
            ));
        }
        if by_name.insert(b.name.as_str(), k).is_some() {
            return Err(MaglevError::model(
                format!("bodies[{}]", b.name),
                "duplicate body name",
            ));
        }
    }
    for b in &spec.bodies {
        if let Some(p) = &b.joint.parent {
            if !by_name.contains_key(p.as_str()) {
                return Err(MaglevError::model(
                    format!("bodies[{}].joint.parent", b.name),
                    format!("no body named `{p}`"),
                ));
            }
        }
    }
    let mut placed = vec![false; spec.bodies.len()];
    let mut order = Vec::with_capacity(spec.bodies.len());
    while order.len() < spec.bodies.len() {
        let before = order.len();
        for (k, b) in spec.bodies.iter().enumerate() {
            let ready = match &b.joint.parent {
                None => true,
                Some(p) => placed[by_name[p.as_str()]],
            };
            if !placed[k] && ready {
                placed[k] = true;
                order.push(k);
            }
        }
        if order.len() == before {
            let stuck: Vec<&str> = spec
                .bodies
                .iter()
                .zip(&placed)
                .filter(|(_, &p)| !p)
                .map(|(b, _)| b.name.as_str())
                .collect();
            return Err(MaglevError::model(
                format!("bodies[{}].joint.parent", stuck[0]),
                format!("the parents of {stuck:?} form a cycle (no path to the ground)"),
            ));
        }
    }
    Ok(order)
}

fn lookup(map: &HashMap<&str, usize>, name: &str, path: &str, what: &str) -> Result<usize> {
    map.get(name)
        .copied()
        .ok_or_else(|| MaglevError::model(path, format!("no {what} named `{name}`")))
}

fn finite_vector(name: &str, v: &[f64; 3], unit: &str) -> Result<Vector3<f64>> {
    for (k, x) in v.iter().enumerate() {
        check_finite(&format!("{name}[{k}]"), *x, unit)?;
    }
    Ok(Vector3::from_column_slice(v))
}

fn unit_vector(name: &str, v: &[f64; 3]) -> Result<Vector3<f64>> {
    let u = finite_vector(name, v, "direction")?;
    let n = u.norm();
    if n < 1e-12 {
        return Err(MaglevError::parameter(
            name,
            format!("{v:?}"),
            "a non-zero direction",
        ));
    }
    Ok(u / n)
}

fn quaternion(name: &str, q: &[f64; 4]) -> Result<Matrix3<f64>> {
    let n = q.iter().map(|x| x * x).sum::<f64>().sqrt();
    if !n.is_finite() || n < 1e-12 {
        return Err(MaglevError::parameter(
            name,
            format!("{q:?}"),
            "a finite non-zero quaternion [w, x, y, z]",
        ));
    }
    Ok(*unit_quaternion(q).to_rotation_matrix().matrix())
}

fn inertia_tensor(name: &str, m: &[[f64; 3]; 3]) -> Result<Matrix3<f64>> {
    let t = Matrix3::from_fn(|r, c| m[r][c]);
    if t.iter().any(|x| !x.is_finite()) {
        return Err(MaglevError::parameter(
            name,
            format!("{m:?}"),
            "finite (kg·m²)",
        ));
    }
    let scale = t.abs().max().max(f64::MIN_POSITIVE);
    if (t - t.transpose()).abs().max() > 1e-9 * scale {
        return Err(MaglevError::parameter(name, format!("{m:?}"), "symmetric"));
    }
    let eig = SymmetricEigen::new(t).eigenvalues;
    let (a, b, c) = (eig[0], eig[1], eig[2]);
    if a.min(b).min(c) <= 0.0 {
        return Err(MaglevError::parameter(
            name,
            format!("{m:?} (principal moments {a:.6e}, {b:.6e}, {c:.6e})"),
            "positive definite (all principal moments > 0 kg·m²)",
        ));
    }
    let tol = 1e-9 * (a + b + c);
    if a + b < c - tol || b + c < a - tol || a + c < b - tol {
        return Err(MaglevError::parameter(
            name,
            format!("{m:?} (principal moments {a:.6e}, {b:.6e}, {c:.6e})"),
            "a physical inertia (each principal moment <= the sum of the other two)",
        ));
    }
    Ok(t)
}

fn joint(path: &str, j: &JointSpec) -> Result<Joint> {
    let axis = |kind: &str| -> Result<Vector3<f64>> {
        match &j.axis {
            Some(a) => unit_vector(&format!("{path}.axis"), a),
            None => Err(MaglevError::model(
                path,
                format!("a {kind} joint needs an `axis`"),
            )),
        }
    };
    Ok(match j.kind {
        JointType::Free => Joint::Free,
        JointType::Fixed => Joint::Fixed,
        JointType::Prismatic => Joint::Prismatic {
            axis: axis("prismatic")?,
        },
        JointType::Revolute => Joint::Revolute {
            axis: axis("revolute")?,
        },
        JointType::Track => {
            return Err(MaglevError::model(
                path,
                "a track joint is built from the guideway",
            ))
        }
    })
}

fn joint_initial(path: &str, joint: &Joint, j: &JointSpec) -> Result<(Vec<f64>, Vec<f64>)> {
    let mut q = match &j.q0 {
        Some(q) => q.clone(),
        None => joint.rest_q(),
    };
    let v = match &j.v0 {
        Some(v) => v.clone(),
        None => vec![0.0; joint.nv()],
    };
    if q.len() != joint.nq() {
        return Err(MaglevError::parameter(
            format!("{path}.q0"),
            format!("{q:?}"),
            format!("a list of {} coordinates", joint.nq()),
        ));
    }
    if v.len() != joint.nv() {
        return Err(MaglevError::parameter(
            format!("{path}.v0"),
            format!("{v:?}"),
            format!("a list of {} velocities", joint.nv()),
        ));
    }
    for (k, x) in q.iter().chain(&v).enumerate() {
        check_finite(&format!("{path}.initial[{k}]"), *x, "SI")?;
    }
    if let Joint::Free = joint {
        let n = q[3..7].iter().map(|x| x * x).sum::<f64>().sqrt();
        if n < 1e-12 {
            return Err(MaglevError::parameter(
                format!("{path}.q0[3..7]"),
                format!("{:?}", &q[3..7]),
                "a non-zero quaternion",
            ));
        }
        joint.normalize_q_inplace(&mut q);
    }
    Ok((q, v))
}

fn state_names(tree: &Tree) -> (Vec<String>, Vec<StateKind>) {
    use StateKind::{Angle, AngularVelocity, Length, Velocity};
    let mut q = Vec::new();
    let mut v = Vec::new();
    for b in &tree.bodies {
        let n = &b.name;
        let put = |list: &mut Vec<(String, StateKind)>, c: &str, kind| {
            list.push((format!("{n}.{c}"), kind));
        };
        match b.joint {
            Joint::Free => {
                for c in ["x", "y", "z"] {
                    put(&mut q, c, Length);
                }
                for c in ["qw", "qx", "qy", "qz"] {
                    put(&mut q, c, Angle);
                }
                for c in ["wx", "wy", "wz"] {
                    put(&mut v, c, AngularVelocity);
                }
                for c in ["vx", "vy", "vz"] {
                    put(&mut v, c, Velocity);
                }
            }
            Joint::Fixed | Joint::Track(_) => {}
            Joint::Prismatic { .. } => {
                put(&mut q, "s", Length);
                put(&mut v, "s_rate", Velocity);
            }
            Joint::Revolute { .. } => {
                put(&mut q, "angle", Angle);
                put(&mut v, "angle_rate", AngularVelocity);
            }
        }
    }
    q.extend(v);
    q.into_iter().unzip()
}

/// Rejects an initial pose that puts a magnet segment at or beyond its force law's
/// singular gap (`c + c_pm <= 0`).
fn check_initial_gaps(model: &Model) -> Result<()> {
    let mut ws = model.workspace();
    model.kinematics_inplace(0.0, model.initial_state(), &mut ws);
    for m in &model.magnets {
        let gap = m.min_segment_gap(&model.rails[m.rail], &ws.bodies, model.initial_state());
        if gap <= m.law.singular_gap() {
            return Err(MaglevError::parameter(
                format!("magnets[{}] initial gap", m.name),
                format!("{gap} m"),
                format!("> {} m (c + c_pm > 0)", m.law.singular_gap()),
            ));
        }
    }
    Ok(())
}

fn vector6(name: &str, v: &[f64; 6], unit: &str, non_negative: bool) -> Result<Vector6<f64>> {
    for (k, x) in v.iter().enumerate() {
        let field = format!("{name}[{k}]");
        if non_negative {
            check_non_negative(&field, *x, unit)?;
        } else {
            check_finite(&field, *x, unit)?;
        }
    }
    Ok(Vector6::from_column_slice(v))
}

/// Validates one force element and resolves its markers.
fn element(e: &ElementSpec, markers: &HashMap<&str, usize>) -> Result<ForceElement> {
    let (name, marker_i, marker_j) = match e {
        ElementSpec::Spring {
            name,
            marker_i,
            marker_j,
            ..
        }
        | ElementSpec::Bushing {
            name,
            marker_i,
            marker_j,
            ..
        }
        | ElementSpec::AirSpring {
            name,
            marker_i,
            marker_j,
            ..
        }
        | ElementSpec::Torsion {
            name,
            marker_i,
            marker_j,
            ..
        }
        | ElementSpec::Stop {
            name,
            marker_i,
            marker_j,
            ..
        } => (name, marker_i, Some(marker_j)),
        ElementSpec::Force { name, marker_i, .. } => (name, marker_i, None),
    };
    let path = format!("elements[{name}]");
    let i = lookup(markers, marker_i, &format!("{path}.marker_i"), "marker")?;
    let j = match marker_j {
        Some(m) => lookup(markers, m, &format!("{path}.marker_j"), "marker")?,
        None => i,
    };
    if marker_j.is_some() && i == j {
        return Err(MaglevError::model(
            format!("{path}.marker_j"),
            "must differ from marker_i",
        ));
    }
    let nonneg =
        |field: &str, v: f64, unit: &str| check_non_negative(&format!("{path}.{field}"), v, unit);
    let finite =
        |field: &str, v: f64, unit: &str| check_finite(&format!("{path}.{field}"), v, unit);
    let kind = match *e {
        ElementSpec::Spring {
            stiffness,
            damping,
            free_length,
            preload,
            ..
        } => ElementKind::Spring {
            stiffness: nonneg("stiffness", stiffness, "N/m")?,
            damping: nonneg("damping", damping, "N·s/m")?,
            free_length: nonneg("free_length", free_length, "m")?,
            preload: finite("preload", preload, "N")?,
        },
        ElementSpec::Bushing {
            ref stiffness,
            ref damping,
            ref offset,
            ref preload,
            ..
        } => {
            let stiffness = vector6(
                &format!("{path}.stiffness"),
                stiffness,
                "N/m, N·m/rad",
                true,
            )?;
            let damping = vector6(
                &format!("{path}.damping"),
                damping,
                "N·s/m, N·m·s/rad",
                true,
            )?;
            ElementKind::Bushing {
                rotational: (3..6).any(|k| stiffness[k] != 0.0 || damping[k] != 0.0),
                stiffness,
                damping,
                offset: vector6(&format!("{path}.offset"), offset, "m, rad", false)?,
                preload: vector6(&format!("{path}.preload"), preload, "N, N·m", false)?,
            }
        }
        ElementSpec::AirSpring {
            vertical_stiffness,
            vertical_damping,
            lateral_stiffness,
            lateral_damping,
            free_height,
            preload,
            ..
        } => {
            let kv = nonneg("vertical_stiffness", vertical_stiffness, "N/m")?;
            let cv = nonneg("vertical_damping", vertical_damping, "N·s/m")?;
            let kl = nonneg("lateral_stiffness", lateral_stiffness, "N/m")?;
            let cl = nonneg("lateral_damping", lateral_damping, "N·s/m")?;
            ElementKind::Bushing {
                stiffness: Vector6::new(kl, kl, kv, 0.0, 0.0, 0.0),
                damping: Vector6::new(cl, cl, cv, 0.0, 0.0, 0.0),
                offset: Vector6::new(
                    0.0,
                    0.0,
                    finite("free_height", free_height, "m")?,
                    0.0,
                    0.0,
                    0.0,
                ),
                preload: Vector6::new(0.0, 0.0, finite("preload", preload, "N")?, 0.0, 0.0, 0.0),
                rotational: false,
            }
        }
        ElementSpec::Torsion {
            stiffness,
            damping,
            free_angle,
            preload,
            ..
        } => ElementKind::Torsion {
            stiffness: nonneg("stiffness", stiffness, "N·m/rad")?,
            damping: nonneg("damping", damping, "N·m·s/rad")?,
            free_angle: finite("free_angle", free_angle, "rad")?,
            preload: finite("preload", preload, "N·m")?,
        },
        ElementSpec::Stop {
            lower,
            upper,
            stiffness,
            damping,
            ..
        } => {
            let lower = match lower {
                Some(v) => finite("lower", v, "m")?,
                None => f64::NEG_INFINITY,
            };
            let upper = match upper {
                Some(v) => finite("upper", v, "m")?,
                None => f64::INFINITY,
            };
            if lower >= upper {
                return Err(MaglevError::parameter(
                    format!("{path}.upper"),
                    upper,
                    format!("> lower = {lower} m"),
                ));
            }
            ElementKind::Stop {
                lower,
                upper,
                stiffness: check_positive(&format!("{path}.stiffness"), stiffness, "N/m")?,
                damping: nonneg("damping", damping, "N·s/m")?,
            }
        }
        ElementSpec::Force {
            ref force,
            ref moment,
            ..
        } => ElementKind::Force {
            force: finite_vector(&format!("{path}.force"), force, "N")?,
            moment: finite_vector(&format!("{path}.moment"), moment, "N·m")?,
        },
    };
    Ok(ForceElement {
        name: name.clone(),
        marker_i: i,
        marker_j: j,
        kind,
    })
}
