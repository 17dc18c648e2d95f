//! Validation of a magnet's parts — force law, coil, controller and its timing — and of
//! how they fit together in the chain.

use std::sync::Arc;

use super::spec::{CoilSpec, ControllerSpec, DriverSpec, ReferenceSpec, SamplingSpec};
use crate::control::{ControlLaw, Controller, PiecewiseLinear, Sampling};
use crate::error::{check_finite, check_non_negative, check_positive, MaglevError, Result};
use crate::magnet::law::ForceLawSpec;
use crate::magnet::table::{ForceTable, TableSpec};
use crate::magnet::{Coil, CommandKind, CurrentDriver, ForceLaw, Magnet, VoltageCoil};

/// Tables already built for this model, so that magnets with the same table share one
/// (`Arc`) set of spline surfaces.
#[derive(Default)]
pub(super) struct TableCache {
    built: Vec<(TableSpec, Arc<ForceTable>)>,
}

impl TableCache {
    /// Builds every shared table of the spec (`tables`), so that a bad one is refused by
    /// name even if no magnet refers to it.
    pub(super) fn check_shared(
        &mut self,
        shared: &std::collections::BTreeMap<String, TableSpec>,
    ) -> Result<()> {
        for (name, table) in shared {
            if self.built.iter().any(|(s, _)| s == table) {
                continue;
            }
            let built = Arc::new(ForceTable::from_spec(&format!("tables[{name}]"), table)?);
            self.built.push((table.clone(), built));
        }
        Ok(())
    }

    /// The law of `spec`, sharing the spline surfaces of an identical table built before;
    /// a `table_ref` is looked up in `shared` (the spec's `tables`).
    pub(super) fn force_law(
        &mut self,
        path: &str,
        spec: &ForceLawSpec,
        shared: &std::collections::BTreeMap<String, TableSpec>,
    ) -> Result<ForceLaw> {
        let table = match spec {
            ForceLawSpec::Table(table) => table,
            ForceLawSpec::TableRef { name } => shared.get(name).ok_or_else(|| {
                MaglevError::model(
                    format!("{path}.name"),
                    format!("no table named {name:?} in the spec's tables"),
                )
            })?,
            _ => return force_law(path, spec),
        };
        if let Some((_, built)) = self.built.iter().find(|(s, _)| s == table) {
            return Ok(ForceLaw::Table(Arc::clone(built)));
        }
        let built = Arc::new(ForceTable::from_spec(path, table)?);
        self.built.push((table.clone(), Arc::clone(&built)));
        Ok(ForceLaw::Table(built))
    }
}

/// Checks every coefficient of a force law spec and builds it; errors name `path`.
pub fn force_law(path: &str, law: &ForceLawSpec) -> Result<ForceLaw> {
    Ok(match law {
        ForceLawSpec::EmPm {
            k,
            i_pm,
            c_pm,
            pole_width,
            leakage_inductance,
        } => ForceLaw::EmPm {
            k: check_positive(&format!("{path}.k"), *k, "N·m²/A²")?,
            i_pm: check_finite(&format!("{path}.i_pm"), *i_pm, "A")?,
            c_pm: check_non_negative(&format!("{path}.c_pm"), *c_pm, "m")?,
            pole_width: pole_width
                .map(|w| check_positive(&format!("{path}.pole_width"), w, "m"))
                .transpose()?,
            leakage_inductance: check_non_negative(
                &format!("{path}.leakage_inductance"),
                *leakage_inductance,
                "H",
            )?,
        },
        ForceLawSpec::Linear {
            f0,
            k_c,
            k_i,
            c0,
            i0,
            inductance,
            lateral_stiffness,
            pole_width,
        } => {
            let pole_width = pole_width
                .map(|w| check_positive(&format!("{path}.pole_width"), w, "m"))
                .transpose()?;
            if pole_width.is_some() && *lateral_stiffness != 0.0 {
                return Err(MaglevError::parameter(
                    format!("{path}.lateral_stiffness"),
                    *lateral_stiffness,
                    "0 with a pole_width (the U-core guidance replaces the linear one)",
                ));
            }
            ForceLaw::Linear {
                f0: check_finite(&format!("{path}.f0"), *f0, "N")?,
                k_c: check_finite(&format!("{path}.k_c"), *k_c, "N/m")?,
                k_i: check_finite(&format!("{path}.k_i"), *k_i, "N/A")?,
                c0: check_finite(&format!("{path}.c0"), *c0, "m")?,
                i0: check_finite(&format!("{path}.i0"), *i0, "A")?,
                inductance: check_non_negative(&format!("{path}.inductance"), *inductance, "H")?,
                lateral_stiffness: check_non_negative(
                    &format!("{path}.lateral_stiffness"),
                    *lateral_stiffness,
                    "N/m",
                )?,
                pole_width,
            }
        }
        ForceLawSpec::Table(spec) => ForceLaw::Table(Arc::new(ForceTable::from_spec(path, spec)?)),
        ForceLawSpec::TableRef { name } => {
            return Err(MaglevError::model(
                format!("{path}.name"),
                format!("a table reference ({name:?}) needs the model's tables: give the table"),
            ))
        }
    })
}

/// The coil from `coil` or the older `driver` form (exactly one of them).
pub(super) fn coil(
    path: &str,
    driver: Option<&DriverSpec>,
    coil: Option<&CoilSpec>,
) -> Result<Coil> {
    let current = |prefix: &str, cutoff: f64, limit: f64| -> Result<Coil> {
        Ok(Coil::Current(CurrentDriver {
            cutoff: check_positive(&format!("{prefix}.cutoff"), cutoff, "rad/s")?,
            current_limit: check_positive(&format!("{prefix}.current_limit"), limit, "A")?,
        }))
    };
    match (driver, coil) {
        (Some(d), None) => current(&format!("{path}.driver"), d.cutoff, d.current_limit),
        (
            None,
            Some(CoilSpec::Current {
                cutoff,
                current_limit,
            }),
        ) => current(&format!("{path}.coil"), *cutoff, *current_limit),
        (
            None,
            Some(CoilSpec::Voltage {
                resistance,
                supply_voltage,
                current_limit,
                current_loop_gain,
            }),
        ) => {
            let p = format!("{path}.coil");
            Ok(Coil::Voltage(VoltageCoil {
                resistance: check_positive(&format!("{p}.resistance"), *resistance, "Ω")?,
                supply_voltage: check_positive(
                    &format!("{p}.supply_voltage"),
                    *supply_voltage,
                    "V",
                )?,
                current_limit: match current_limit {
                    Some(l) => check_positive(&format!("{p}.current_limit"), *l, "A")?,
                    None => f64::INFINITY,
                },
                current_loop_gain: current_loop_gain
                    .map(|g| check_positive(&format!("{p}.current_loop_gain"), g, "V/A"))
                    .transpose()?,
            }))
        }
        (Some(_), Some(_)) => Err(MaglevError::model(
            format!("{path}.coil"),
            "give either `coil` or the older `driver`, not both",
        )),
        (None, None) => Err(MaglevError::model(
            format!("{path}.coil"),
            "missing: a magnet needs a coil (current driver or voltage coil)",
        )),
    }
}

fn reference(path: &str, reference: &ReferenceSpec) -> Result<PiecewiseLinear> {
    let (times, values) = (&reference.times, &reference.values);
    if times.is_empty() || times.len() != values.len() {
        return Err(MaglevError::parameter(
            path,
            format!("{} times and {} values", times.len(), values.len()),
            "at least one knot, as many times as values",
        ));
    }
    for (k, (t, v)) in times.iter().zip(values).enumerate() {
        check_finite(&format!("{path}.times[{k}]"), *t, "s")?;
        check_finite(&format!("{path}.values[{k}]"), *v, "m")?;
        if k > 0 && *t <= times[k - 1] {
            return Err(MaglevError::parameter(
                format!("{path}.times[{k}]"),
                t,
                format!(
                    "> the previous knot time {} s (strictly increasing)",
                    times[k - 1]
                ),
            ));
        }
    }
    Ok(PiecewiseLinear::new(times.clone(), values.clone()))
}

fn sampling(path: &str, s: &SamplingSpec) -> Result<Sampling> {
    Ok(Sampling {
        period: check_positive(&format!("{path}.period"), s.period, "s")?,
        delay: s.delay,
        noise_std: check_non_negative(&format!("{path}.noise_std"), s.noise_std, "m")?,
        quantum: match check_non_negative(&format!("{path}.quantum"), s.quantum, "m")? {
            q if q != 0.0 && q < 1e-15 => {
                return Err(MaglevError::parameter(
                    format!("{path}.quantum"),
                    format!("{q:e}"),
                    "0 (none) or >= 1e-15 m",
                ))
            }
            q => q,
        },
        seed: s.seed,
    })
}

/// Checks a controller spec and builds it.
pub(super) fn controller(path: &str, c: &ControllerSpec) -> Result<Controller> {
    let f = |name: &str, v: f64, unit: &str| check_finite(&format!("{path}.{name}"), v, unit);
    let (law, on_time, off_time, reference_spec, sampling_spec) = match c {
        ControllerSpec::Pd {
            k_p,
            k_d,
            i_bias,
            on_time,
            off_time,
            reference,
            sampling,
        } => (
            ControlLaw::Pd {
                k_p: f("k_p", *k_p, "A/m")?,
                k_d: f("k_d", *k_d, "A·s/m")?,
                i_bias: f("i_bias", *i_bias, "A")?,
            },
            on_time,
            off_time,
            reference,
            sampling,
        ),
        ControllerSpec::StateFeedback {
            k_gap,
            k_gap_rate,
            k_current,
            u_bias,
            i_bias,
            on_time,
            off_time,
            reference,
            sampling,
        } => (
            ControlLaw::StateFeedback {
                k_gap: f("k_gap", *k_gap, "V/m")?,
                k_gap_rate: f("k_gap_rate", *k_gap_rate, "V·s/m")?,
                k_current: f("k_current", *k_current, "V/A")?,
                u_bias: f("u_bias", *u_bias, "V")?,
                i_bias: f("i_bias", *i_bias, "A")?,
            },
            on_time,
            off_time,
            reference,
            sampling,
        ),
    };
    let on_time = f("on_time", *on_time, "s")?;
    let off_time = match off_time {
        Some(t) => {
            f("off_time", *t, "s")?;
            if *t <= on_time {
                return Err(MaglevError::parameter(
                    format!("{path}.off_time"),
                    t,
                    format!("> on_time = {on_time} s"),
                ));
            }
            *t
        }
        None => f64::INFINITY,
    };
    Ok(Controller {
        law,
        on_time,
        off_time,
        reference: reference(&format!("{path}.reference"), reference_spec)?,
        sampling: sampling_spec
            .as_ref()
            .map(|s| sampling(&format!("{path}.sampling"), s))
            .transpose()?,
    })
}

/// Checks that the parts of one magnet fit: a voltage coil needs a law with a flux
/// linkage and, under a current command, an inner current loop; a current driver takes
/// only current commands.
pub(super) fn check_chain(
    path: &str,
    law: &ForceLaw,
    coil: &Coil,
    controller: Option<&Controller>,
) -> Result<()> {
    let kind = controller.map(Controller::command_kind);
    match coil {
        Coil::Current(_) => {
            if kind == Some(CommandKind::Voltage) {
                return Err(MaglevError::model(
                    format!("{path}.controller"),
                    "a state-feedback controller commands a voltage: it needs a voltage coil",
                ));
            }
        }
        Coil::Voltage(v) => {
            if !law.has_flux() {
                return Err(MaglevError::model(
                    format!("{path}.law"),
                    "a voltage coil needs a flux linkage: a table with `flux_linkage`, an \
                     EM-PM law, or a linear law with `inductance` > 0",
                ));
            }
            if kind == Some(CommandKind::Current) && v.current_loop_gain.is_none() {
                return Err(MaglevError::model(
                    format!("{path}.coil.current_loop_gain"),
                    "missing: a PD controller commands a current, so a voltage coil under it \
                     needs an inner current loop gain [V/A]",
                ));
            }
        }
    }
    Ok(())
}

/// The distinct sample periods of the magnets' controllers, ascending.
pub(super) fn sample_periods(magnets: &[Magnet]) -> Vec<f64> {
    let mut periods: Vec<f64> = magnets
        .iter()
        .filter_map(|m| Some(m.controller.as_ref()?.sampling.as_ref()?.period))
        .collect();
    periods.sort_by(f64::total_cmp);
    periods.dedup();
    periods
}
