//! The coil of a magnet and what drives it: an ideal current driver (a first-order lag on
//! the current command) or a voltage-driven coil with resistance, incremental inductance
//! and back-EMF behind a chopper with a supply-voltage limit.
//!
//! Both carry one state, the coil current `i` [A]. The voltage coil's electrical equation
//! is seed 000 Eq 2 in its nonlinear form: with the coil's flux linkage `ψ(i, c_k, y_k)`
//! summed over the pole-face segments `k`,
//!
//! `u = R i + dψ/dt = R i + (∂ψ/∂i) di/dt + Σ_k (∂ψ/∂c_k ċ_k + ∂ψ/∂y_k ẏ_k)`,
//!
//! so `di/dt = (u − R i − e) / L_inc` with the back-EMF `e` and the incremental inductance
//! `L_inc = Σ_k ∂ψ/∂i`.

use crate::state::{StateDecl, StateKind};

/// First-order current driver (seed 001 Eqs 4, 7): `di/dt = ω_c (i_ref − i)` with the
/// command saturated to `±current_limit` by the controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurrentDriver {
    /// Cut-off angular frequency `ω_c` [rad/s]; reference default 500.
    pub cutoff: f64,
    /// Command limit [A]; reference default 10.
    pub current_limit: f64,
}

impl CurrentDriver {
    /// Current rate [A/s] for a command `current_ref` [A] and the coil current `current` [A].
    #[inline]
    pub fn current_rate(&self, current_ref: f64, current: f64) -> f64 {
        self.cutoff * (current_ref - current)
    }
}

/// A voltage-driven coil behind a chopper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VoltageCoil {
    /// Coil resistance `R` [Ω], > 0.
    pub resistance: f64,
    /// Chopper supply voltage [V], > 0: the applied voltage is clipped to `±supply_voltage`.
    pub supply_voltage: f64,
    /// Current limit [A] (`+∞`: none): at `|i| ≥ limit` the chopper applies no voltage
    /// beyond the one that would hold the current at the limit (`± R limit + e`, resistive
    /// drop and back-EMF), so a current past it returns to it.
    pub current_limit: f64,
    /// Gain [V/A] of the chopper's inner current loop when the controller commands a
    /// current: `u = R i_ref + g (i_ref − i)`. Needed with a current-commanding controller.
    pub current_loop_gain: Option<f64>,
}

impl VoltageCoil {
    /// The voltage [V] the chopper applies for a voltage command `command` [V] at the coil
    /// current `current` [A] and back-EMF `back_emf` [V]: clipped to the supply, and at the
    /// current limit no more than what holds the current there.
    #[inline]
    pub fn applied_voltage(&self, command: f64, current: f64, back_emf: f64) -> f64 {
        let supply = self.supply_voltage;
        let mut u = command.clamp(-supply, supply);
        let at_limit = self.current_limit.min(current.abs()).copysign(current);
        let hold = (self.resistance * at_limit + back_emf).clamp(-supply, supply);
        let beyond_upper = current >= self.current_limit && u > hold;
        let beyond_lower = current <= -self.current_limit && u < hold;
        if beyond_upper || beyond_lower {
            u = hold;
        }
        u
    }

    /// Current rate [A/s] for the applied voltage `voltage` [V], coil current [A], back-EMF
    /// `back_emf` [V] and incremental inductance [H].
    #[inline]
    pub fn current_rate(&self, voltage: f64, current: f64, back_emf: f64, inductance: f64) -> f64 {
        (voltage - self.resistance * current - back_emf) / inductance
    }
}

/// What commands a coil: a current [A] (PD controllers) or a voltage [V] (state feedback).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CommandKind {
    /// A current command [A].
    Current,
    /// A voltage command [V].
    Voltage,
}

/// The coil of a magnet.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Coil {
    /// An ideal current source with a first-order lag.
    Current(CurrentDriver),
    /// A voltage-driven coil.
    Voltage(VoltageCoil),
}

/// What a coil evaluation gives: its state's rate and the voltage across it.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CoilOutput {
    /// Current rate [A/s].
    pub current_rate: f64,
    /// Voltage applied to the coil [V] (0 for the current driver, which does not model it).
    pub voltage: f64,
}

impl Coil {
    /// The states it declares: the coil current.
    pub fn states(&self, magnet: &str, initial_current: f64) -> Vec<StateDecl> {
        vec![StateDecl::new(
            format!("{magnet}.current"),
            StateKind::Current,
            initial_current,
        )]
    }

    /// The largest current a current-commanding controller may ask for [A].
    pub fn command_limit(&self) -> f64 {
        match self {
            Coil::Current(d) => d.current_limit,
            Coil::Voltage(v) => v.current_limit,
        }
    }

    /// Whether its rate needs the flux linkage's partials (incremental inductance and
    /// back-EMF from the segments' gap and lateral rates).
    pub fn needs_flux(&self) -> bool {
        matches!(self, Coil::Voltage(_))
    }

    /// The coil's rate for a `command` of `kind`, the current [A], the back-EMF [V] and the
    /// incremental inductance [H] (the last two unused by the current driver).
    #[inline]
    pub fn evaluate(
        &self,
        command: f64,
        kind: CommandKind,
        current: f64,
        back_emf: f64,
        inductance: f64,
    ) -> CoilOutput {
        match self {
            Coil::Current(d) => CoilOutput {
                current_rate: d.current_rate(command, current),
                voltage: 0.0,
            },
            Coil::Voltage(v) => {
                let command_voltage = match kind {
                    CommandKind::Voltage => command,
                    CommandKind::Current => {
                        let gain = v.current_loop_gain.unwrap_or(0.0);
                        v.resistance * command + gain * (command - current)
                    }
                };
                let voltage = v.applied_voltage(command_voltage, current, back_emf);
                CoilOutput {
                    current_rate: v.current_rate(voltage, current, back_emf, inductance),
                    voltage,
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chopper_clips_to_the_supply_and_holds_at_the_current_limit() {
        let coil = VoltageCoil {
            resistance: 1.0,
            supply_voltage: 300.0,
            current_limit: 50.0,
            current_loop_gain: None,
        };
        assert_eq!(coil.applied_voltage(500.0, 10.0, 0.0), 300.0);
        assert_eq!(coil.applied_voltage(-500.0, 10.0, 0.0), -300.0);
        assert_eq!(coil.applied_voltage(100.0, 50.0, 0.0), 50.0);
        assert_eq!(coil.applied_voltage(-100.0, 50.0, 0.0), -100.0);
        // At the limit the current holds, back-EMF and all: rate 0; past it, it returns.
        for e in [0.0, 20.0, -20.0] {
            let u = coil.applied_voltage(100.0, 50.0, e);
            assert_eq!(coil.current_rate(u, 50.0, e, 0.1), 0.0);
            let u = coil.applied_voltage(100.0, 55.0, e);
            assert!((coil.current_rate(u, 55.0, e, 0.1) + 5.0 / 0.1).abs() < 1e-9);
            let u = coil.applied_voltage(-100.0, -55.0, e);
            assert!((coil.current_rate(u, -55.0, e, 0.1) - 5.0 / 0.1).abs() < 1e-9);
        }
    }

    #[test]
    fn current_loop_follows_its_command() {
        let coil = Coil::Voltage(VoltageCoil {
            resistance: 2.0,
            supply_voltage: 1e6,
            current_limit: f64::INFINITY,
            current_loop_gain: Some(40.0),
        });
        // At i = i_ref the loop applies exactly R i: no rate.
        let out = coil.evaluate(5.0, CommandKind::Current, 5.0, 0.0, 0.1);
        assert!(out.current_rate.abs() < 1e-12);
        assert_eq!(out.voltage, 10.0);
        // Below it, the rate is (R + g) (i_ref − i) / L.
        let out = coil.evaluate(5.0, CommandKind::Current, 4.0, 0.0, 0.1);
        assert!((out.current_rate - 42.0 / 0.1).abs() < 1e-9);
    }
}
