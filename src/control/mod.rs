//! Gap controllers: a PD current command or a state-feedback voltage command on the
//! measured gap, gap rate and coil current, each either continuous or sampled (a digital
//! controller with zero-order hold, an optional one-sample computational delay, seeded
//! gap-sensor noise and quantisation).

pub mod reference;
pub mod sampling;

pub use reference::PiecewiseLinear;
pub use sampling::Sampling;

use crate::magnet::coil::CommandKind;
use crate::state::{StateDecl, StateKind};

/// What the controller reads.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Measurement {
    /// Sensor gap [m].
    pub gap: f64,
    /// Sensor gap rate [m/s].
    pub gap_rate: f64,
    /// Coil current [A].
    pub current: f64,
}

/// The control law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ControlLaw {
    /// PD on the gap (seed 001 Eq 6 around the bias current), a current command:
    /// `i_ref = clip(i_bias + k_p (c − c_ref(t)) + k_d ċ, ±limit)`. The derivative acts on
    /// the measured gap rate, so a reference ramp causes no derivative kick.
    Pd {
        /// Proportional gain [A/m].
        k_p: f64,
        /// Derivative gain [A·s/m].
        k_d: f64,
        /// Bias (equilibrium) current [A].
        i_bias: f64,
    },
    /// State feedback on gap, gap rate and current, a voltage command (LQR on the
    /// linearised magnet with its electrical state):
    /// `u = u_bias − k_gap (c − c_ref(t)) − k_gap_rate ċ − k_current (i − i_bias)`.
    StateFeedback {
        /// Gain on the gap error [V/m].
        k_gap: f64,
        /// Gain on the gap rate [V·s/m].
        k_gap_rate: f64,
        /// Gain on the current error [V/A].
        k_current: f64,
        /// Bias voltage [V] (`R i_bias` at equilibrium).
        u_bias: f64,
        /// Bias current [A].
        i_bias: f64,
    },
}

/// A gap controller of one magnet: its law, when it is on, its gap reference, and its
/// timing (continuous, or sampled with held outputs as states of its own).
#[derive(Debug, Clone, PartialEq)]
pub struct Controller {
    /// The control law.
    pub law: ControlLaw,
    /// Switch-on time [s].
    pub on_time: f64,
    /// Switch-off time [s] (`+∞`: never).
    pub off_time: f64,
    /// Gap reference [m] over time [s].
    pub reference: PiecewiseLinear,
    /// Digital timing; `None`: continuous.
    pub sampling: Option<Sampling>,
}

impl Controller {
    /// What the command is: a current or a voltage.
    pub fn command_kind(&self) -> CommandKind {
        match self.law {
            ControlLaw::Pd { .. } => CommandKind::Current,
            ControlLaw::StateFeedback { .. } => CommandKind::Voltage,
        }
    }

    /// Whether the controller is on during a step whose mode is decided at `mode_time` [s]
    /// (the step midpoint, so that a switch at a step boundary takes effect exactly there).
    #[inline]
    pub fn is_on(&self, mode_time: f64) -> bool {
        mode_time >= self.on_time && mode_time < self.off_time
    }

    /// The law's command at time `t` [s] for a measurement, while on (`limit` [A] clips a
    /// current command).
    #[inline]
    pub fn law_command(&self, t: f64, m: &Measurement, limit: f64) -> f64 {
        let error = m.gap - self.reference.value(t);
        match self.law {
            ControlLaw::Pd { k_p, k_d, i_bias } => {
                (i_bias + k_p * error + k_d * m.gap_rate).clamp(-limit, limit)
            }
            ControlLaw::StateFeedback {
                k_gap,
                k_gap_rate,
                k_current,
                u_bias,
                i_bias,
            } => {
                u_bias - k_gap * error - k_gap_rate * m.gap_rate - k_current * (m.current - i_bias)
            }
        }
    }

    /// The command acting now: the held output of a sampled controller (its first own
    /// state) unless `continuous`, else the live command (0 while off).
    #[inline]
    pub fn command(
        &self,
        (mode_time, t, continuous): (f64, f64, bool),
        m: &Measurement,
        limit: f64,
        own_states: &[f64],
    ) -> f64 {
        if self.sampling.is_some() && !continuous {
            return own_states[0];
        }
        if self.is_on(mode_time) {
            self.law_command(t, m, limit)
        } else {
            0.0
        }
    }

    /// How many states it declares (see [`Controller::states`]).
    #[inline]
    pub fn n_states(&self) -> usize {
        match &self.sampling {
            None => 0,
            Some(s) => 1 + usize::from(s.delay),
        }
    }

    /// The states it declares: a sampled controller's held output, and with a delay the
    /// output computed at the last sample, waiting for the next.
    pub fn states(&self, magnet: &str) -> Vec<StateDecl> {
        let Some(sampling) = &self.sampling else {
            return Vec::new();
        };
        let mut out = vec![StateDecl::new(
            format!("{magnet}.held_command"),
            StateKind::Held,
            0.0,
        )];
        if sampling.delay {
            out.push(StateDecl::new(
                format!("{magnet}.pending_command"),
                StateKind::Held,
                0.0,
            ));
        }
        out
    }

    /// At the sample instant `t` [s] (sample number `k`): measures (with noise and
    /// quantisation on the gap), computes the law, and updates the held outputs.
    pub fn sample_inplace(
        &self,
        t: f64,
        k: u64,
        stream: u64,
        m: &Measurement,
        limit: f64,
        own_states: &mut [f64],
    ) {
        let Some(sampling) = &self.sampling else {
            return;
        };
        let measured = Measurement {
            gap: sampling.measure_gap(m.gap, k, stream),
            ..*m
        };
        let fresh = if t >= self.on_time && t < self.off_time {
            self.law_command(t, &measured, limit)
        } else {
            0.0
        };
        if sampling.delay {
            own_states[0] = own_states[1];
            own_states[1] = fresh;
        } else {
            own_states[0] = fresh;
        }
    }

    /// Times [s] where the command is discontinuous or has a kink in time.
    pub fn breakpoints(&self) -> impl Iterator<Item = f64> + '_ {
        std::iter::once(self.on_time)
            .chain(std::iter::once(self.off_time))
            .chain(self.reference.times().iter().copied())
            .filter(|t| t.is_finite())
    }
}
