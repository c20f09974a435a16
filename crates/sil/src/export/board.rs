//! A scenario's robot and SMC-NDO gains as the board's parameter file: the TOML that
//! `ndo-smc-ctl load FILE` reads (`crates/host/src/load.rs`; tables `robot`, `gains`,
//! `observer`, each key a field of that parameter group). The tables are the link's own
//! parameter types (`ndo_smc_protocol::link`), so the file has the board's field names. The other groups (motor,
//! encoder, safety, telemetry) are the board's own and are left out, so `load` keeps
//! the board's values for them.
//!
//! The robot is the controller's nominal model ([`nominal_params`]: no mass or inertia
//! mismatch factors, torque limits ±`torque_limit`), the gains are the scenario's
//! `[smc_ndo]` table, the values the f32 the core runs with.

use std::path::Path;

use ndo_smc::{Discretisation, SwitchingLaw};
use ndo_smc_protocol::link::{GainsWire, LawWire, ObserverWire, RobotWire};
use serde::Serialize;

use crate::output;
use crate::scenario::Scenario;
use crate::sim::law::nominal_params;

/// Why a board parameter file was not written.
#[derive(Debug, thiserror::Error)]
pub enum BoardParamsError {
    /// `--preset` names no `[robots.NAME]` table and no built-in preset.
    #[error(
        "--preset {0}: no [robots.{0}] table in the scenario and no built-in preset of that name"
    )]
    UnknownPreset(String),
    /// TOML serialisation.
    #[error("board parameters: {0}")]
    Toml(#[from] toml::ser::Error),
    /// Writing the file.
    #[error(transparent)]
    Write(#[from] output::OutputError),
}

/// The file's three tables.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BoardParams {
    /// The robot.
    pub robot: RobotWire,
    /// The sliding-mode gains.
    pub gains: GainsWire,
    /// The observer.
    pub observer: ObserverWire,
}

impl BoardParams {
    /// The board parameters of `scenario`'s preset `preset` with its `[smc_ndo]` gains.
    ///
    /// # Errors
    /// [`BoardParamsError::UnknownPreset`] if the scenario has no such robot.
    pub fn of(scenario: &Scenario, preset: &str) -> Result<Self, BoardParamsError> {
        let robot = scenario
            .robot(preset)
            .ok_or_else(|| BoardParamsError::UnknownPreset(preset.to_owned()))?;
        let r = nominal_params(&robot);
        let g = scenario.smc_ndo;
        Ok(Self {
            robot: RobotWire {
                mass: r.mass,
                yaw_inertia: r.yaw_inertia,
                wheel_radius: r.wheel_radius,
                track_width: r.track_width,
                wheel_inertia: r.wheel_inertia,
                viscous_friction: r.viscous_friction,
                torque_min: [r.torque_min.right, r.torque_min.left],
                torque_max: [r.torque_max.right, r.torque_max.left],
            },
            gains: GainsWire {
                lambda: g.lambda,
                switching_gain: g.switching_gain,
                boundary_layer: g.boundary_layer,
                law: match g.law {
                    SwitchingLaw::BoundaryLayer => LawWire::BoundaryLayer,
                    SwitchingLaw::Sign => LawWire::Sign,
                },
            },
            observer: ObserverWire {
                enabled: true,
                gain: g.observer.gain,
                forward_euler: g.observer.discretisation == Discretisation::ForwardEuler,
            },
        })
    }

    /// The file's text: a comment naming the source, then the tables. Each `f32` is
    /// printed in its shortest form (0.05, not 0.05000000074505806), which reads back
    /// as the same `f32`.
    ///
    /// # Errors
    /// TOML serialisation.
    pub fn to_toml(&self, source: &str) -> Result<String, BoardParamsError> {
        let mut table = toml::Table::try_from(self)?;
        for (_, group) in table.iter_mut() {
            if let toml::Value::Table(t) = group {
                shortest_floats(t);
            }
        }
        Ok(format!(
            "# Board parameters from {source} (ndo-smc-sil board-params).\n\
             # Load with `ndo-smc-ctl load FILE`; the other groups keep the board's values.\n\n{}",
            toml::to_string(&table)?
        ))
    }
}

/// Every float of `t` (and of its arrays) as the shortest decimal of the `f32` it was.
fn shortest_floats(t: &mut toml::Table) {
    fn shorten(v: &mut toml::Value) {
        match v {
            toml::Value::Float(x) => {
                #[allow(clippy::cast_possible_truncation)] // the value came from an f32
                let narrow = *x as f32;
                if let Ok(short) = narrow.to_string().parse::<f64>() {
                    *x = short;
                }
            }
            toml::Value::Array(a) => a.iter_mut().for_each(shorten),
            _ => {}
        }
    }
    t.iter_mut().for_each(|(_, v)| shorten(v));
}

/// Writes the board parameter file of `scenario`'s preset `preset` to `out`
/// (`source` names the scenario in the file's comment).
///
/// # Errors
/// [`BoardParamsError`]: an unknown preset, serialisation, or the write.
pub fn write(
    scenario: &Scenario,
    preset: &str,
    source: &str,
    out: &Path,
) -> Result<BoardParams, BoardParamsError> {
    let params = BoardParams::of(scenario, preset)?;
    let text = params.to_toml(source)?;
    output::write_atomic(out, text.as_bytes())?;
    Ok(params)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_reference_robot_and_gains_are_written_as_the_f32_the_core_runs() {
        let s = Scenario::default();
        let p = BoardParams::of(&s, "paper-figures").unwrap();
        let robot = nominal_params(&s.robot("paper-figures").unwrap());
        assert_eq!(p.robot.mass, robot.mass);
        assert_eq!(p.robot.torque_max, [robot.torque_max.right; 2]);
        assert_eq!(p.gains.lambda, s.smc_ndo.lambda);
        assert_eq!(p.observer.gain, s.smc_ndo.observer.gain);
        let text = p.to_toml("the reference scenario").unwrap();
        let back: toml::Table = toml::from_str(&text).unwrap();
        let keys: Vec<&str> = back.keys().map(String::as_str).collect();
        assert_eq!(keys, ["gains", "observer", "robot"]);
    }

    #[test]
    fn an_unknown_preset_is_named() {
        let e = BoardParams::of(&Scenario::default(), "no-such-bot").unwrap_err();
        assert!(e.to_string().contains("--preset no-such-bot"), "{e}");
    }
}
