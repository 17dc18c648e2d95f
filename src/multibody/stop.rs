//! Unilateral gap stops: landing skids (the body rests on them at the landing gap) and the
//! stuck limit (the magnet touching the rail), as stiff one-sided spring-dampers.

use nalgebra::Vector3;

/// Which side of a stop is in contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Contact {
    /// Free.
    #[default]
    None,
    /// Resting on the landing skid (gap beyond the landing gap).
    Landing,
    /// Touching the rail (gap below the stuck gap).
    Rail,
}

/// A unilateral stop acting along a rail's gap normal at a point on a body.
///
/// With penetration `δ = c − c_land > 0` the force on the body towards the rail is
/// `max(0, k δ + d ċ)`; with `δ = c_stuck − c > 0` the force away from the rail is
/// `max(0, k δ − d ċ)`. The `max` keeps the contact from pulling (no sticking).
#[derive(Debug, Clone)]
pub struct GapStop {
    /// Unique name.
    pub name: String,
    /// Index of the body carrying the stop point.
    pub body: usize,
    /// Index of the rail.
    pub rail: usize,
    /// Stop point in body coordinates [m].
    pub point: Vector3<f64>,
    /// Landing gap [m] (`+∞`: none).
    pub landing_gap: f64,
    /// Stuck gap [m] (`−∞`: none).
    pub stuck_gap: f64,
    /// Contact stiffness [N/m].
    pub stiffness: f64,
    /// Contact damping [N·s/m].
    pub damping: f64,
    /// The magnet whose own sensor reads this rail at this body point, if any: the stop
    /// reuses its lookup instead of repeating it.
    pub sensor_of: Option<usize>,
}

impl GapStop {
    /// Contact side at a gap [m].
    #[inline]
    pub fn contact(&self, gap: f64) -> Contact {
        if gap > self.landing_gap {
            Contact::Landing
        } else if gap < self.stuck_gap {
            Contact::Rail
        } else {
            Contact::None
        }
    }

    /// Force on the body along the gap normal [N] (positive towards the rail).
    #[inline]
    pub fn normal_force(&self, gap: f64, gap_rate: f64) -> f64 {
        match self.contact(gap) {
            Contact::Landing => {
                (self.stiffness * (gap - self.landing_gap) + self.damping * gap_rate).max(0.0)
            }
            Contact::Rail => {
                -(self.stiffness * (self.stuck_gap - gap) - self.damping * gap_rate).max(0.0)
            }
            Contact::None => 0.0,
        }
    }
}
