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

use ndo_smc_protocol::link::{EncoderWire, GainsWire, MotorWire, ObserverWire, RobotWire};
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
    /// The encoder (resolution, the speed estimator's kind and bandwidth), when the
    /// scenario fits one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub encoder: Option<KnownFields<EncoderWire>>,
    /// The motor (its electrical constants and gear ratio), when the scenario has one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub motor: Option<KnownFields<MotorWire>>,
}

/// A board parameter group of which the file sets only the fields a scenario knows: it
/// serialises as `wire` without the keys in `board_owned` (the mounting, the duty limit,
/// the confirmed polarity), which `load` leaves at the board's values. The fields live
/// in one struct, the protocol's; `wire`'s board-owned fields hold placeholders that are
/// never written.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KnownFields<W> {
    /// The group, its board-owned fields at placeholder values.
    pub wire: W,
    /// The keys the file leaves out.
    pub board_owned: &'static [&'static str],
}

/// The encoder group's keys that stay the board's: its wiring.
pub const ENCODER_BOARD_OWNED: &[&str] = &["invert", "polarity_confirmed"];
/// The motor group's keys that stay the board's: its wiring and the bridge's duty limit.
pub const MOTOR_BOARD_OWNED: &[&str] = &["max_duty", "invert"];

impl<W> core::ops::Deref for KnownFields<W> {
    type Target = W;
    fn deref(&self) -> &W {
        &self.wire
    }
}

impl<W: Serialize> Serialize for KnownFields<W> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut table = toml::Table::try_from(&self.wire).map_err(serde::ser::Error::custom)?;
        for key in self.board_owned {
            table.remove(*key);
        }
        table.serialize(serializer)
    }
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
            encoder: scenario.estimator().map(|e| KnownFields {
                wire: EncoderWire {
                    counts_per_rev: e.counts_per_rev,
                    estimator: e.kind,
                    bandwidth: e.bandwidth,
                    invert: [false; 2],
                    polarity_confirmed: false,
                },
                board_owned: ENCODER_BOARD_OWNED,
            }),
            motor: scenario.plant.motor.as_ref().map(|m| {
                #[allow(clippy::cast_possible_truncation)] // the board's parameters are f32
                let f = |x: f64| x as f32;
                KnownFields {
                    wire: MotorWire {
                        torque_constant: f(m.torque_constant),
                        back_emf_constant: f(m.back_emf_constant),
                        resistance: f(m.resistance),
                        gear_ratio: f(m.gear_ratio),
                        gear_efficiency: f(m.gear_efficiency),
                        supply_voltage: f(m.supply_voltage),
                        max_duty: 1.0,
                        invert: [false; 2],
                    },
                    board_owned: MOTOR_BOARD_OWNED,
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
            (1440, ndo_smc::EstimatorKind::Pll, 40.0)
        );
        assert_eq!(p.motor.expect("a motor").gear_ratio, 30.0);
        let text = p.to_toml("a scenario").unwrap();
        let back: toml::Table = toml::from_str(&text).unwrap();
        assert_eq!(back["encoder"]["estimator"].as_str(), Some("pll"), "{text}");
        let written = |t: &str| {
            back[t]
                .as_table()
                .unwrap()
                .keys()
                .cloned()
                .collect::<Vec<_>>()
        };
        assert_eq!(
            written("encoder"),
            ["bandwidth", "counts_per_rev", "estimator"]
        );
        assert_eq!(
            written("motor"),
            [
                "back_emf_constant",
                "gear_efficiency",
                "gear_ratio",
                "resistance",
                "supply_voltage",
                "torque_constant"
            ]
        );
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
