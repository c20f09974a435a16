//! End-to-end: SIL logs of the excitation, identified; the outputs and the snippet.

use super::accuracy::{Case, Floor, draw_robot, run_case};
use super::command::{
    ESTIMATE_FILE, ExciteRequest, IdentifyRequest, SNIPPET_FILE, run_excite, run_identify,
};
use super::excite::ExcitationConfig;
use super::figure::FIGURE_FILE;
use super::model::Geometry;
use super::pipeline::DEFAULT_CUTOFF_HZ;
use crate::controller::Controller;
use crate::plan::Plan;
use crate::scenario::Scenario;
use std::path::{Path, PathBuf};

/// Short logs keep the debug `cargo test` fast; the full table is the
/// `identify_accuracy` example's.
const SHORT_S: f64 = 20.0;

#[test]
fn drawn_robots_on_a_flat_floor_are_recovered_with_speed_noise() {
    for robot_seed in [101, 102] {
        let case = Case {
            robot_seed,
            floor: Floor::Flat,
            speed_noise: 0.005,
            duration_s: SHORT_S,
            log_every: 1,
        };
        let r = run_case(&case).unwrap();
        let robot = draw_robot(robot_seed);
        assert!((5.0..=66.0).contains(&r.mass), "{robot:?}");
        assert!(r.mass_error.abs() < 0.03, "m: {r:?}");
        assert!(r.yaw_inertia_error.abs() < 0.03, "I: {r:?}");
        assert!(r.viscous_error.abs() < 0.10, "b_w: {r:?}");
        assert!(r.r_squared > 0.99, "{r:?}");
    }
}

#[test]
fn the_rough_floor_s_force_is_what_the_model_leaves_unexplained() {
    let case = |floor| Case {
        robot_seed: 103,
        floor,
        speed_noise: 0.005,
        duration_s: SHORT_S,
        log_every: 1,
    };
    let flat = run_case(&case(Floor::Flat)).unwrap();
    let rough = run_case(&case(Floor::Rough)).unwrap();
    // The terrain's random force and its region-dependent friction are no part of the
    // model: they stay in the residual (what the NDO estimates) and bias the viscous term.
    assert!(
        rough.residual_share > 10.0 * flat.residual_share,
        "{flat:?} {rough:?}"
    );
    assert!(rough.r_squared < flat.r_squared, "{flat:?} {rough:?}");
    assert!(
        rough.viscous_error.abs() > flat.viscous_error.abs(),
        "{flat:?} {rough:?}"
    );
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ndo-smc-identify-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn excite_and_identify_from_files_write_a_snippet_that_runs_as_a_scenario() {
    let dir = temp_dir("files");
    let log = dir.join("log.csv");
    let profile = dir.join("profile.csv");
    let outcome = run_excite(&ExciteRequest {
        config: ExcitationConfig {
            duration_s: SHORT_S,
            ..ExcitationConfig::default()
        },
        profile: None,
        write_profile: Some(profile.clone()),
        scenario: None,
        preset: Some("paper-figures".into()),
        controller: Controller::SmcNdo,
        speed_noise: Some(0.005),
        log: Some(log.clone()),
    })
    .unwrap();
    assert_eq!(outcome.files, vec![profile, log.clone()]);
    let reference = Scenario::reference().unwrap();
    let robot = reference.robot("paper-figures").unwrap();
    let out = dir.join("out");
    // The geometry and the wheel inertia from the scenario's robot, as `--scenario` gives them.
    let request = IdentifyRequest {
        log,
        scenario: Some(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper.toml")),
        preset: Some("paper-figures".into()),
        geometry: None,
        wheel_inertia: None,
        cutoff_hz: DEFAULT_CUTOFF_HZ,
        update: false,
        name: Some("mybot".into()),
        out: out.clone(),
    };
    let options = request.options().unwrap();
    assert_eq!(
        options.geometry,
        Some(Geometry {
            wheel_radius: robot.wheel_radius,
            track_width: robot.track_width,
        })
    );
    assert_eq!(options.wheel_inertia, robot.wheel_inertia);
    let found = run_identify(&request).unwrap();
    for f in [ESTIMATE_FILE, FIGURE_FILE, SNIPPET_FILE] {
        assert!(out.join(f).is_file(), "{f}");
    }
    // The reference floor is rough: the plant mass within 10 %.
    let body = found.estimate.body.unwrap();
    assert!(
        (body.mass.value / robot.plant_mass() - 1.0).abs() < 0.10,
        "{body:?}"
    );

    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join(ESTIMATE_FILE)).unwrap()).unwrap();
    assert_eq!(json["body"]["mass"]["value"], body.mass.value);
    assert!(json["body"]["mass"]["std_error"].as_f64().unwrap() > 0.0);
    assert!(json["viscous_friction"]["std_error"].is_number());
    let svg = std::fs::read_to_string(out.join(FIGURE_FILE)).unwrap();
    for label in [
        "right wheel",
        "left wheel",
        "residual [N m]",
        "model",
        "t [s]",
    ] {
        assert!(svg.contains(label), "{label}");
    }

    let snippet = std::fs::read_to_string(out.join(SNIPPET_FILE)).unwrap();
    assert_eq!(Some(&snippet), found.snippet.as_ref());
    let text = format!(
        "presets = [\"mybot\"]\ncontrollers = [\"smc_ndo\"]\n[run]\nduration_s = 10.0\nperiod_s = 0.001\n\n{snippet}"
    );
    let scenario = Scenario::from_toml_str(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
    let parsed = scenario.robot("mybot").unwrap();
    assert!(
        (parsed.mass / body.mass.value - 1.0).abs() < 1e-5,
        "{parsed:?}"
    );
    assert!((parsed.yaw_inertia / body.yaw_inertia.value - 1.0).abs() < 1e-5);
    assert_eq!(parsed.wheel_inertia, robot.wheel_inertia);
    assert_eq!((parsed.mass_factor, parsed.inertia_factor), (1.0, 1.0));
    let plan = Plan::new(&scenario, &[], &[]).unwrap();
    assert_eq!(plan.presets.len(), 1);
    assert!((plan.presets[0].setup.plant.robot.plant_mass() / body.mass.value - 1.0).abs() < 1e-5);
}

/// The default profile run with smc on the reference robot, written nowhere.
fn smc_excitation() -> ExciteRequest {
    ExciteRequest {
        config: ExcitationConfig::default(),
        profile: None,
        write_profile: None,
        scenario: None,
        preset: None,
        controller: Controller::Smc,
        speed_noise: None,
        log: None,
    }
}

#[test]
fn without_the_geometry_there_is_no_snippet_and_a_bad_name_is_refused() {
    let dir = temp_dir("nogeo");
    let log = dir.join("log.csv");
    run_excite(&ExciteRequest {
        config: ExcitationConfig {
            duration_s: 12.0,
            ..ExcitationConfig::default()
        },
        log: Some(log.clone()),
        ..smc_excitation()
    })
    .unwrap();
    let req = IdentifyRequest {
        log,
        scenario: None,
        preset: None,
        geometry: None,
        wheel_inertia: None,
        cutoff_hz: DEFAULT_CUTOFF_HZ,
        update: false,
        name: Some("bot".into()),
        out: dir.join("out"),
    };
    let found = run_identify(&req).unwrap();
    assert!(found.snippet.is_none() && found.estimate.body.is_none());
    assert!(!dir.join("out").join(SNIPPET_FILE).exists());
    assert!(found.estimate.inertia_diagonal.value > 0.0);
    let bad = IdentifyRequest {
        name: Some("a b".into()),
        ..req
    };
    assert!(
        run_identify(&bad)
            .unwrap_err()
            .to_string()
            .contains("--name")
    );
    let none = run_excite(&smc_excitation());
    assert!(none.unwrap_err().to_string().contains("--write-profile"));
}
