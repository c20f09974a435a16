//! `ndo-smc-sil new`: the starter scenario for the options given, checked before it is
//! written, with a path that ends run for as long as it takes.

use super::SilError;
use crate::cli::NewArgs;
use crate::output::write_atomic;
use crate::plan::Plan;
use crate::scenario::starter::Starter;
use crate::scenario::{PathKind, Scenario, ScenarioError};
use crate::sim::path::Trajectory;

/// Rest after a path's end \[s\]: the robot settles, and the metrics are not diluted by a
/// long stop.
const REST_AFTER_END_S: f64 = 2.0;

/// `ndo-smc-sil new`: writes a starter scenario for the robot and path of `args`, after
/// checking that it parses and that every selected controller accepts the robot. A path
/// that ends (waypoints, segments) sets the run's length: its end plus
/// [`REST_AFTER_END_S`], in whole seconds.
///
/// # Errors
/// [`SilError::NewOption`] naming the option whose value the scenario refuses, a file
/// that exists (without `--force`), or one that cannot be written.
pub fn write_starter(args: &NewArgs) -> Result<(), SilError> {
    let waypoints: Vec<[f64; 2]> = args.waypoints.iter().flat_map(|p| p.0.clone()).collect();
    let path = match (args.path, waypoints.is_empty()) {
        (None, true) => PathKind::Lemniscate,
        (None, false) | (Some(PathKind::Waypoints), _) => PathKind::Waypoints,
        (Some(p), true) => p,
        (Some(_), false) => {
            return Err(SilError::NewOption {
                option: "--waypoints".into(),
                message: "only with --path waypoints (or without --path)".into(),
            });
        }
    };
    let mut starter = Starter {
        name: args.name.clone(),
        mass: args.mass,
        yaw_inertia: args.yaw_inertia,
        wheel_radius: args.wheel_radius,
        track_width: args.track_width,
        torque_limit: args.torque_limit,
        path,
        waypoints,
        speed: args.speed,
        encoder_counts: args.encoder_counts,
        ..Starter::default()
    };
    let scenario = Scenario::from_toml_str(&starter.toml()).map_err(|e| as_option(&e))?;
    if path != PathKind::Csv {
        let trajectory = Trajectory::new(&scenario.reference, None).map_err(|e| as_option(&e))?;
        if let Some(end) = trajectory.duration_s() {
            starter.duration_s = (end + REST_AFTER_END_S).ceil().max(10.0);
        }
    }
    let text = starter.toml();
    let scenario = Scenario::from_toml_str(&text).map_err(|e| as_option(&e))?;
    if path != PathKind::Csv {
        let plan = Plan::new(&scenario, &[], &[]).map_err(|e| as_option(&e))?;
        for w in &plan.warnings {
            eprintln!("ndo-smc-sil new: warning: {w}");
        }
    }
    if args.out.exists() && !args.force {
        return Err(SilError::Exists(args.out.clone()));
    }
    write_atomic(&args.out, text.as_bytes())?;
    Ok(())
}

/// The option of `new` behind a field of the starter it wrote: `robots.NAME.mass` is
/// `--mass`, `reference.points[1]` is `--waypoints`; the line of a file the user never
/// saw is left out.
fn as_option(e: &ScenarioError) -> SilError {
    let field = e.path.rsplit('.').next().unwrap_or(&e.path);
    let field = field.split('[').next().unwrap_or(field);
    let option = match field {
        "points" => "--waypoints".to_string(),
        "counts_per_rev" => "--encoder-counts".to_string(),
        "mass" | "yaw_inertia" | "wheel_radius" | "track_width" | "torque_limit" | "speed" => {
            format!("--{}", field.replace('_', "-"))
        }
        _ => format!("the starter's {}", e.path),
    };
    SilError::NewOption {
        option,
        message: e.message.clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::{Cli, Command};
    use clap::Parser;

    fn new_args(args: &[&str]) -> NewArgs {
        let cli = Cli::try_parse_from(["ndo-smc-sil", "new"].iter().chain(args)).unwrap();
        match cli.command {
            Some(Command::New(a)) => a,
            other => panic!("{other:?}"),
        }
    }

    fn out(name: &str) -> String {
        let dir = std::env::temp_dir().join(format!("ndo-smc-new-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join(name).display().to_string()
    }

    #[test]
    fn waypoints_and_speed_set_the_path_and_the_run_ends_2_s_after_it() {
        let file = out("rect.toml");
        let args = new_args(&[
            "--mass",
            "12",
            "--yaw-inertia",
            "0.12",
            "--waypoints",
            "0,0",
            "2,0",
            "2,1.5",
            "0,1.5",
            "--speed",
            "0.4",
            "--out",
            &file,
            "--force",
        ]);
        write_starter(&args).unwrap();
        let s = Scenario::from_file(std::path::Path::new(&file)).unwrap();
        assert_eq!(s.reference.kind, PathKind::Waypoints);
        assert_eq!(
            s.reference.points,
            [[0.0, 0.0], [2.0, 0.0], [2.0, 1.5], [0.0, 1.5]]
        );
        assert_eq!(s.reference.speed, 0.4);
        let end = Trajectory::new(&s.reference, None)
            .unwrap()
            .duration_s()
            .unwrap();
        assert!(end > 10.0 && end < 20.0, "{end}");
        assert_eq!(s.run.duration_s, (end + REST_AFTER_END_S).ceil());
        // A closed path keeps the starter's 40 s.
        let file = out("lemniscate.toml");
        write_starter(&new_args(&["--out", &file, "--force"])).unwrap();
        let s = Scenario::from_file(std::path::Path::new(&file)).unwrap();
        assert_eq!(s.run.duration_s, 40.0);
    }

    #[test]
    fn a_value_the_scenario_refuses_is_named_by_its_option() {
        let file = out("refused.toml");
        let e = write_starter(&new_args(&["--waypoints", "0,0", "2,0", "--out", &file]))
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("--waypoints:") && e.contains("segments"),
            "{e}"
        );
        assert!(
            !e.contains("(line "),
            "no line of a file never written: {e}"
        );
        let e = write_starter(&new_args(&[
            "--path",
            "circle",
            "--waypoints",
            "0,0",
            "1,1",
        ]))
        .unwrap_err()
        .to_string();
        assert!(e.starts_with("--waypoints:"), "{e}");
        assert!(!std::path::Path::new(&file).exists());
    }
}
