//! A scenario's robot and SMC-NDO gains as the board's parameter file: the TOML that
//! `ndo-smc-ctl load FILE` reads (`crates/host/src/load.rs`; tables `robot`, `gains`,
//! `observer`, each key a field of that parameter group). The tables are the link's own
//! parameter types (`ndo_smc_protocol::link`), so the file has the board's field names.
//! With `[plant.sensor.encoder]` the file has an `encoder` table too (resolution, the
//! estimator's kind and bandwidth as the scenario's controllers read them), with
//! `[plant.motor]` a `motor` table (its electrical constants and gear ratio); both leave
//! the mounting (`invert`) and the duty limit out, which are the board's wiring. Safety
//! and telemetry are the board's own, so `load` keeps the board's values for them.
//!
//! The robot is the controller's nominal model ([`nominal_params`]: no mass or inertia
//! mismatch factors, torque limits ±`torque_limit`), the gains are the scenario's
//! `[smc_ndo]` table, the values the f32 the core runs with.

use std::path::Path;

use ndo_smc_protocol::link::{EstimatorWire, GainsWire, ObserverWire, RobotWire};
use serde::Serialize;

use super::shortest::shortest_floats;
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

/// The file's tables.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BoardParams {
    /// The robot.
    pub robot: RobotWire,
    /// The sliding-mode gains.
    pub gains: GainsWire,
    /// The observer.
    pub observer: ObserverWire,
    /// The encoder and its speed estimator, when the scenario fits one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub encoder: Option<EncoderTable>,
    /// The motor, when the scenario has one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub motor: Option<MotorTable>,
}

/// The fields of the board's encoder group (`EncoderWire`) a scenario knows; the
/// mounting stays the board's.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EncoderTable {
    /// Counts per wheel revolution after quadrature decoding.
    pub counts_per_rev: u32,
    /// The speed estimator.
    pub estimator: EstimatorWire,
    /// Its bandwidth ω₀ \[rad/s\].
    pub bandwidth: f32,
}

/// The fields of the board's motor group (`MotorWire`) a scenario knows; the mounting
/// and the duty limit stay the board's.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MotorTable {
    /// k_t \[N m/A\].
    pub torque_constant: f32,
    /// k_e \[V s/rad\].
    pub back_emf_constant: f32,
    /// R \[Ω\].
    pub resistance: f32,
    /// N = motor speed / wheel speed \[–\].
    pub gear_ratio: f32,
    /// η \[–\].
    pub gear_efficiency: f32,
    /// V_s \[V\].
    pub supply_voltage: f32,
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
        Ok(Self {
            robot: RobotWire::from(nominal_params(&robot)),
            gains: scenario.smc_ndo.smc(),
            observer: ObserverWire::from(Some(scenario.smc_ndo.observer)),
            encoder: scenario.estimator().map(|e| EncoderTable {
                counts_per_rev: e.counts_per_rev,
                estimator: e.kind,
                bandwidth: e.bandwidth,
            }),
            motor: scenario.plant.motor.as_ref().map(|m| {
                #[allow(clippy::cast_possible_truncation)] // the board's parameters are f32
                let f = |x: f64| x as f32;
                MotorTable {
                    torque_constant: f(m.torque_constant),
                    back_emf_constant: f(m.back_emf_constant),
                    resistance: f(m.resistance),
                    gear_ratio: f(m.gear_ratio),
                    gear_efficiency: f(m.gear_efficiency),
                    supply_voltage: f(m.supply_voltage),
                }
            }),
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
        shortest_floats(&mut table);
        Ok(format!(
            "# Board parameters from {source} (ndo-smc-sil board-params).\n\
             # Load with `ndo-smc-ctl load FILE`; the other groups keep the board's values.\n\n{}",
            toml::to_string(&table)?
        ))
    }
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
        assert_eq!(p.gains, s.smc_ndo.smc);
        assert_eq!(p.observer.gain, s.smc_ndo.observer.gain);
        let text = p.to_toml("the reference scenario").unwrap();
        let back: toml::Table = toml::from_str(&text).unwrap();
        let keys: Vec<&str> = back.keys().map(String::as_str).collect();
        assert_eq!(keys, ["gains", "observer", "robot"]);
    }

    #[test]
    fn an_encoder_and_a_motor_are_written_without_the_board_s_mounting() {
        let s = Scenario::from_toml_str(
            "[plant.sensor.encoder]\ncounts_per_rev = 1440\n\
             [speed_estimator]\nkind = \"pll\"\nbandwidth = 40.0\n\
             [plant.motor]\ngear_ratio = 30.0\n",
        )
        .unwrap();
        let p = BoardParams::of(&s, "paper-figures").unwrap();
        let e = p.encoder.expect("an encoder is fitted");
        assert_eq!(
            (e.counts_per_rev, e.estimator, e.bandwidth),
            (1440, EstimatorWire::Pll, 40.0)
        );
        assert_eq!(p.motor.expect("a motor").gear_ratio, 30.0);
        let text = p.to_toml("a scenario").unwrap();
        let back: toml::Table = toml::from_str(&text).unwrap();
        assert_eq!(back["encoder"]["estimator"].as_str(), Some("pll"), "{text}");
        assert!(back["encoder"].get("invert").is_none() && back["motor"].get("invert").is_none());
        // Without an encoder the controllers read the ideal speed: no table.
        assert!(
            BoardParams::of(&Scenario::default(), "paper-figures")
                .unwrap()
                .encoder
                .is_none()
        );
    }

    #[test]
    fn an_unknown_preset_is_named() {
        let e = BoardParams::of(&Scenario::default(), "no-such-bot").unwrap_err();
        assert!(e.to_string().contains("--preset no-such-bot"), "{e}");
    }
}
