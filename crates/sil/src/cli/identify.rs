//! `ndo-smc-sil identify` and `ndo-smc-sil excite` arguments.

use crate::controller::Controller;
use crate::identify::command::{ExciteRequest, IdentifyRequest};
use crate::identify::excite::ExcitationConfig;
use crate::identify::model::{Geometry, check_name};
use crate::identify::pipeline::DEFAULT_CUTOFF_HZ;
use std::path::PathBuf;

fn geometry(text: &str) -> Result<Geometry, String> {
    Geometry::parse(text).map_err(|e| e.to_string())
}

fn name(text: &str) -> Result<String, String> {
    check_name(text).map_err(|e| e.to_string())?;
    Ok(text.to_string())
}

/// `ndo-smc-sil identify`'s arguments (SI units).
#[derive(Debug, Clone, PartialEq, clap::Args)]
pub struct IdentifyArgs {
    /// The log: CSV with t_s, tau_r_nm, tau_l_nm, w_r_rad_s, w_l_rad_s (a SIL trace or
    /// `ndo-smc-ctl log`'s telemetry; other columns are ignored).
    #[arg(long, value_name = "FILE")]
    pub log: PathBuf,
    /// The scenario whose robot (--preset, default its first) gives the geometry and the
    /// wheel inertia (--geometry and --wheel-inertia override them).
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
    /// The scenario's robot preset for --scenario (default: its first).
    #[arg(long, value_name = "NAME", requires = "scenario")]
    pub preset: Option<String>,
    /// Write the identified robot into the --scenario file as its `[robots.NAME]`
    /// table (--name, default the preset), the rest of the file kept.
    #[arg(long, requires = "scenario")]
    pub update: bool,
    /// Wheel radius and track width [m], e.g. 0.05,0.3: gives m, I and the robot snippet.
    #[arg(long, value_name = "R,B", value_parser = geometry)]
    pub geometry: Option<Geometry>,
    /// Reflected wheel inertia I_w per wheel to assume [kg m²] (the log cannot tell it
    /// from m and I; default the --scenario robot's, else 0: folded into them).
    #[arg(long, value_name = "KG_M2")]
    pub wheel_inertia: Option<f64>,
    /// Cutoff of the zero-phase low-pass on every column [Hz].
    #[arg(long, value_name = "HZ", default_value_t = DEFAULT_CUTOFF_HZ)]
    pub cutoff_hz: f64,
    /// Name of the robot table (`[robots.NAME]`; default: the --scenario preset, else
    /// `identified`).
    #[arg(long, value_parser = name)]
    pub name: Option<String>,
    /// Output directory for identify.json, robot.toml and identify_residuals.svg.
    #[arg(long, value_name = "DIR", default_value = "target/identify")]
    pub out: PathBuf,
}

impl IdentifyArgs {
    /// The request these arguments make.
    pub fn request(&self) -> IdentifyRequest {
        IdentifyRequest {
            log: self.log.clone(),
            scenario: self.scenario.clone(),
            preset: self.preset.clone(),
            geometry: self.geometry,
            wheel_inertia: self.wheel_inertia,
            cutoff_hz: self.cutoff_hz,
            update: self.update,
            name: self.name.clone(),
            out: self.out.clone(),
        }
    }
}

/// `ndo-smc-sil excite`'s arguments (SI units).
#[derive(Debug, Clone, PartialEq, clap::Args)]
pub struct ExciteArgs {
    /// Write the profile (CSV t_s,w_r_rad_s,w_l_rad_s, as `ndo-smc-ctl play` reads) here.
    #[arg(long, value_name = "FILE")]
    pub write_profile: Option<PathBuf>,
    /// Record a SIL log (trace CSV) of the profile here.
    #[arg(long, value_name = "FILE")]
    pub log: Option<PathBuf>,
    /// Use this profile instead of generating one.
    #[arg(long, value_name = "FILE")]
    pub profile: Option<PathBuf>,
    /// The robot's wheel speed limit [rad/s]; the profile reaches amplitude × this.
    #[arg(long, value_name = "RAD_S", default_value_t = 16.0)]
    pub max_wheel_speed: f64,
    /// Largest reference as a fraction of --max-wheel-speed, in (0, 1].
    #[arg(long, default_value_t = 0.6)]
    pub amplitude: f64,
    /// Length of the profile [s] (≥ 10); every part scales with it.
    #[arg(long, value_name = "S", default_value_t = 60.0)]
    pub duration: f64,
    /// Seed of the pseudo-random binary part.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Scenario of the SIL recording (default: the reference scenario).
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
    /// Robot preset of the recording (default: the scenario's first).
    #[arg(long, value_name = "NAME")]
    pub preset: Option<String>,
    /// Whose velocity law tracks the profile in the recording.
    #[arg(long, value_enum, default_value = "smc_ndo")]
    pub controller: Controller,
    /// White wheel-speed noise σ for the recording [rad/s] (replaces the scenario's).
    #[arg(long, value_name = "RAD_S")]
    pub speed_noise: Option<f64>,
}

impl ExciteArgs {
    /// The request these arguments make.
    pub fn request(&self) -> ExciteRequest {
        ExciteRequest {
            config: ExcitationConfig {
                max_wheel_speed: self.max_wheel_speed,
                amplitude: self.amplitude,
                duration_s: self.duration,
                seed: self.seed,
                ..ExcitationConfig::default()
            },
            profile: self.profile.clone(),
            write_profile: self.write_profile.clone(),
            scenario: self.scenario.clone(),
            preset: self.preset.clone(),
            controller: self.controller,
            speed_noise: self.speed_noise,
            log: self.log.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::cli::{Cli, Command};
    use clap::Parser;

    fn parse(args: &[&str]) -> Result<Cli, clap::Error> {
        Cli::try_parse_from(std::iter::once("ndo-smc-sil").chain(args.iter().copied()))
    }

    #[test]
    fn identify_takes_the_geometry_as_r_comma_b() {
        let c = parse(&[
            "identify",
            "--log",
            "l.csv",
            "--geometry",
            "0.05,0.3",
            "--name",
            "bot",
        ])
        .unwrap();
        let Some(Command::Identify(a)) = c.command else {
            panic!("{c:?}")
        };
        let r = a.request();
        let g = r.geometry.unwrap();
        assert_eq!((g.wheel_radius, g.track_width), (0.05, 0.3));
        assert_eq!((r.name.as_deref(), r.wheel_inertia), (Some("bot"), None));
        let o = r.options().unwrap();
        assert_eq!(o.wheel_inertia, 0.0, "no scenario: I_w folded into m and I");
        assert!(r.out.ends_with("identify"));
    }

    #[test]
    fn bad_identify_and_excite_arguments_are_named() {
        let e = parse(&["identify", "--log", "l.csv", "--geometry", "0.05"]).unwrap_err();
        assert!(e.to_string().contains("--geometry"), "{e}");
        let e = parse(&["identify", "--log", "l.csv", "--name", "a.b"]).unwrap_err();
        assert!(e.to_string().contains("--name"), "{e}");
        assert!(
            parse(&["identify"])
                .unwrap_err()
                .to_string()
                .contains("--log")
        );
        let e = parse(&["excite", "--controller", "lqr"]).unwrap_err();
        assert!(e.to_string().contains("--controller"), "{e}");
    }

    #[test]
    fn excite_passes_its_options_on() {
        let c = parse(&[
            "excite",
            "--write-profile",
            "p.csv",
            "--amplitude",
            "0.3",
            "--duration",
            "30",
            "--max-wheel-speed",
            "20",
        ])
        .unwrap();
        let Some(Command::Excite(a)) = c.command else {
            panic!("{c:?}")
        };
        let r = a.request();
        assert_eq!(
            (
                r.config.amplitude,
                r.config.duration_s,
                r.config.max_wheel_speed
            ),
            (0.3, 30.0, 20.0)
        );
        assert!(r.log.is_none() && r.write_profile.is_some());
    }
}
