//! `ndo-smc-sil identify` and `ndo-smc-sil excite`: read, fit, write; generate, record.

use super::excite::{ExcitationConfig, ExciteError, Profile};
use super::figure::{FIGURE_FILE, FigureError, render};
use super::log::{Log, LogError};
use super::model::{Estimate, Geometry, ModelError, check_name};
use super::pipeline::{IdentifyError, IdentifyOptions, identify};
use super::record::{RecordError, record};
use crate::controller::Controller;
use crate::output::{OutputError, write_atomic};
use crate::scenario::{Scenario, ScenarioError};
use ndo_smc_plant::SpeedNoiseConfig;
use std::path::{Path, PathBuf};

/// JSON file of the estimates in the output directory.
pub const ESTIMATE_FILE: &str = "identify.json";
/// TOML file of the `[robots.NAME]` snippet in the output directory.
pub const SNIPPET_FILE: &str = "robot.toml";

/// Why `identify` or `excite` failed.
#[derive(Debug, thiserror::Error)]
pub enum CommandError {
    /// The log could not be read.
    #[error(transparent)]
    Log(#[from] LogError),
    /// The log could not be identified.
    #[error(transparent)]
    Identify(#[from] IdentifyError),
    /// The name or the estimate is refused.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The figure could not be drawn.
    #[error(transparent)]
    Figure(#[from] FigureError),
    /// An output could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The profile's options or file are refused.
    #[error(transparent)]
    Excite(#[from] ExciteError),
    /// The scenario is refused.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The SIL run could not start.
    #[error(transparent)]
    Record(#[from] RecordError),
    /// `excite` was given nothing to do, or an option that needs another.
    #[error("excite: {0}")]
    Usage(&'static str),
}

/// What `identify` is asked to do.
#[derive(Debug, Clone, PartialEq)]
pub struct IdentifyRequest {
    /// The CSV log.
    pub log: PathBuf,
    /// A scenario whose robot gives the geometry and the wheel inertia.
    pub scenario: Option<PathBuf>,
    /// That robot's preset (default: the scenario's first).
    pub preset: Option<String>,
    /// Wheel radius and track width (over the scenario's).
    pub geometry: Option<Geometry>,
    /// Reflected wheel inertia to assume \[kg m²\] (over the scenario's; default 0).
    pub wheel_inertia: Option<f64>,
    /// Cutoff of the zero-phase low-pass \[Hz\].
    pub cutoff_hz: f64,
    /// Write the identified `[robots.NAME]` table into the scenario file.
    pub update: bool,
    /// Name of the robot table (default: the scenario's preset, else `identified`).
    pub name: Option<String>,
    /// Output directory.
    pub out: PathBuf,
}

/// A request with the scenario read: the options and the robot table's name.
#[derive(Debug, Clone, PartialEq)]
pub struct Resolved {
    /// Geometry, wheel inertia, cutoff.
    pub options: IdentifyOptions,
    /// The `[robots.NAME]` table's name.
    pub name: String,
}

impl IdentifyRequest {
    /// The options: the given geometry and wheel inertia, else the scenario robot's.
    ///
    /// # Errors
    /// [`CommandError::Scenario`]: the scenario is refused or has no such preset.
    pub fn options(&self) -> Result<IdentifyOptions, CommandError> {
        self.resolve().map(|r| r.options)
    }

    /// The options and the table's name (--name, else the scenario's preset, else
    /// `identified`).
    ///
    /// # Errors
    /// [`CommandError::Scenario`]: the scenario is refused or has no such preset.
    pub fn resolve(&self) -> Result<Resolved, CommandError> {
        let robot = match &self.scenario {
            None => None,
            Some(file) => {
                let scenario = Scenario::from_file(file)?;
                let preset = match &self.preset {
                    Some(p) => p.clone(),
                    None => scenario.presets.first().cloned().ok_or_else(|| {
                        ScenarioError::new("presets", "the scenario has no presets")
                    })?,
                };
                let robot = scenario.robot(&preset).ok_or_else(|| {
                    scenario.locate(ScenarioError::new(
                        "presets",
                        format!("--preset: unknown robot `{preset}`"),
                    ))
                })?;
                Some((preset, robot))
            }
        };
        let name = self
            .name
            .clone()
            .or_else(|| robot.as_ref().map(|(p, _)| p.clone()))
            .unwrap_or_else(|| "identified".to_owned());
        let robot = robot.map(|(_, r)| r);
        Ok(Resolved {
            options: IdentifyOptions {
                geometry: self.geometry.or(robot.as_ref().map(|r| Geometry {
                    wheel_radius: r.wheel_radius,
                    track_width: r.track_width,
                })),
                wheel_inertia: self
                    .wheel_inertia
                    .or(robot.as_ref().map(|r| r.wheel_inertia))
                    .unwrap_or(0.0),
                cutoff_hz: self.cutoff_hz,
            },
            name,
        })
    }
}

/// `scenario`'s text with its `[robots.NAME]` table replaced by (or added as) the one
/// of `snippet`, every other line and comment kept; checked to parse as a scenario.
///
/// # Errors
/// [`CommandError::Scenario`] if the result does not parse as a scenario.
pub fn with_robot(scenario: &str, snippet: &str, name: &str) -> Result<String, CommandError> {
    let invalid = |e: &dyn std::fmt::Display| ScenarioError::new("", e.to_string());
    let mut doc: toml_edit::DocumentMut = scenario.parse().map_err(|e| invalid(&e))?;
    let new: toml_edit::DocumentMut = snippet.parse().map_err(|e| invalid(&e))?;
    let mut table = new
        .get("robots")
        .and_then(|r| r.get(name))
        .cloned()
        .ok_or_else(|| invalid(&format!("the snippet has no [robots.{name}]")))?;
    // The comment above the old table stays above the new one, before the snippet's own.
    let old_prefix = doc
        .get("robots")
        .and_then(|r| r.get(name))
        .and_then(toml_edit::Item::as_table)
        .and_then(|t| t.decor().prefix())
        .and_then(|p| p.as_str())
        .map(str::to_owned);
    if let (Some(old), Some(t)) = (old_prefix, table.as_table_mut()) {
        let own = t
            .decor()
            .prefix()
            .and_then(|p| p.as_str())
            .unwrap_or_default()
            .to_owned();
        t.decor_mut().set_prefix(format!("{old}{own}"));
    }
    let robots = doc
        .entry("robots")
        .or_insert_with(|| {
            let mut t = toml_edit::Table::new();
            t.set_implicit(true);
            toml_edit::Item::Table(t)
        })
        .as_table_mut()
        .ok_or_else(|| invalid(&"`robots` is not a table"))?;
    robots.insert(name, table);
    let text = doc.to_string();
    Scenario::from_toml_str(&text)?;
    Ok(text)
}

/// What `identify` found and wrote.
#[derive(Debug, Clone)]
pub struct IdentifyOutcome {
    /// The estimate.
    pub estimate: Estimate,
    /// The `[robots.NAME]` snippet, when the geometry was given.
    pub snippet: Option<String>,
    /// The files written.
    pub files: Vec<PathBuf>,
}

/// An encoder's failure as an output error for `file`.
fn encode_error(file: &Path, e: &dyn std::fmt::Display) -> OutputError {
    OutputError {
        path: file.to_path_buf(),
        source: std::io::Error::other(e.to_string()),
    }
}

/// Runs `identify`: estimate, figure, JSON and (with the geometry) the robot snippet.
///
/// # Errors
/// [`CommandError`].
pub fn run_identify(req: &IdentifyRequest) -> Result<IdentifyOutcome, CommandError> {
    let Resolved { options, name } = req.resolve()?;
    check_name(&name)?;
    let log = Log::read(&req.log)?;
    let found = identify(&log, &options)?;
    let mut files = Vec::new();
    let json_file = req.out.join(ESTIMATE_FILE);
    let json =
        serde_json::to_string_pretty(&found.estimate).map_err(|e| encode_error(&json_file, &e))?;
    write_atomic(&json_file, json.as_bytes())?;
    files.push(json_file);
    let svg_file = req.out.join(FIGURE_FILE);
    write_atomic(&svg_file, render(&found.regression, &found.fit)?.as_bytes())?;
    files.push(svg_file);
    let source = req.log.display().to_string();
    let snippet = found.estimate.robot_snippet(&name, &source)?;
    if let Some(s) = &snippet {
        let f = req.out.join(SNIPPET_FILE);
        write_atomic(&f, s.as_bytes())?;
        files.push(f);
    }
    if let (true, Some(file), Some(s)) = (req.update, &req.scenario, &snippet) {
        let text = std::fs::read_to_string(file).map_err(|e| OutputError {
            path: file.clone(),
            source: e,
        })?;
        let updated = with_robot(&text, s, &name).map_err(|e| match e {
            CommandError::Scenario(mut e) => {
                e.file = Some(file.clone());
                CommandError::Scenario(e)
            }
            other => other,
        })?;
        write_atomic(file, updated.as_bytes())?;
        files.push(file.clone());
    }
    Ok(IdentifyOutcome {
        estimate: found.estimate,
        snippet,
        files,
    })
}

/// What `excite` is asked to do.
#[derive(Debug, Clone, PartialEq)]
pub struct ExciteRequest {
    /// How to generate the profile (unless `profile` is given).
    pub config: ExcitationConfig,
    /// A profile file to use instead of generating one.
    pub profile: Option<PathBuf>,
    /// Where to write the profile.
    pub write_profile: Option<PathBuf>,
    /// Scenario of the SIL recording (default: the reference scenario).
    pub scenario: Option<PathBuf>,
    /// Robot preset of the recording.
    pub preset: Option<String>,
    /// Whose velocity law tracks the profile.
    pub controller: Controller,
    /// White wheel-speed noise σ for the recording \[rad/s\] (replaces the scenario's).
    pub speed_noise: Option<f64>,
    /// Where to write the SIL log (trace CSV).
    pub log: Option<PathBuf>,
}

/// What `excite` wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct ExciteOutcome {
    /// Profile rows and duration \[s\].
    pub profile_rows: usize,
    /// The profile's duration \[s\].
    pub duration_s: f64,
    /// The files written.
    pub files: Vec<PathBuf>,
}

/// Runs `excite`: writes the profile and/or records a SIL log of it.
///
/// # Errors
/// [`CommandError`].
pub fn run_excite(req: &ExciteRequest) -> Result<ExciteOutcome, CommandError> {
    if req.write_profile.is_none() && req.log.is_none() {
        return Err(CommandError::Usage(
            "give --write-profile FILE and/or --log FILE",
        ));
    }
    let profile = match &req.profile {
        Some(f) => Profile::read(f)?,
        None => Profile::excitation(&req.config)?,
    };
    let mut files = Vec::new();
    if let Some(f) = &req.write_profile {
        let mut bytes = Vec::new();
        profile
            .write_csv(&mut bytes)
            .map_err(|e| encode_error(f, &e))?;
        write_atomic(f, &bytes)?;
        files.push(f.clone());
    }
    if let Some(f) = &req.log {
        let mut scenario = match &req.scenario {
            Some(s) => Scenario::from_file(s)?,
            None => Scenario::reference()?,
        };
        if let Some(sigma) = req.speed_noise {
            if !(sigma.is_finite() && sigma >= 0.0) {
                return Err(CommandError::Usage("--speed-noise must be >= 0 rad/s"));
            }
            scenario.plant.sensor.speed_noise = Some(SpeedNoiseConfig {
                std_dev: sigma,
                seed: scenario.plant.seed ^ 0x5eed,
            });
        }
        let preset = match &req.preset {
            Some(p) => p.clone(),
            None => scenario
                .presets
                .first()
                .cloned()
                .ok_or(CommandError::Usage("the scenario has no presets"))?,
        };
        let trace = record(&scenario, &preset, req.controller, &profile)?;
        let mut bytes = Vec::new();
        trace
            .write_csv(&mut bytes)
            .map_err(|e| encode_error(f, &e))?;
        write_atomic(f, &bytes)?;
        files.push(f.clone());
    }
    Ok(ExciteOutcome {
        profile_rows: profile.t.len(),
        duration_s: profile.duration_s(),
        files,
    })
}
