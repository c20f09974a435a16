//! Scenario loading: the shipped reference file is the spec's scenario, and bad files
//! are rejected with the field path and line before anything runs.

use super::*;
use std::path::Path;

#[test]
fn shipped_reference_file_is_the_spec_scenario() {
    // Default is written from the spec independently of scenarios/paper.toml.
    let s = Scenario::reference().unwrap();
    assert_eq!(s, Scenario::default());
    assert_eq!(s.run.steps(), 40_000);
    assert_eq!(s.initial.unwrap().theta, std::f64::consts::FRAC_PI_2);
    assert_eq!(s.plant.seed, 20_250_930);
    assert_eq!(
        s.plant_config("paper-table").unwrap().robot.wheel_radius,
        0.03
    );
    assert_eq!(
        s.plant_config("paper-figures").unwrap(),
        PlantConfig::default()
    );
}

/// Every check a run makes before it starts: ranges, the controllers' builders (in the
/// plan) and the known deviations (against the verdicts' ids).
fn err(src: &str) -> String {
    let checked = Scenario::from_toml_str(src).and_then(|s| {
        crate::verdict::known::validate_known_deviations(&s)?;
        crate::plan::Plan::new(&s, &[], &[]).map(|_| ())
    });
    checked.unwrap_err().to_string()
}

#[test]
fn parse_errors_name_path_and_line() {
    assert_eq!(
        err("presets = [\"paper-figures\"]\nwindow = 3\n"),
        "window (line 2): unknown field `window`, expected one of `presets`, `controllers`, \
         `run`, `reference`, `initial`, `outer_loop`, `smc`, `smc_ndo`, `smc_ndo_fixed`, `pid`, \
         `pid_fwd`, `robots`, `plant`, `speed_estimator`, `outputs`, `budget`, `studies`, `paper_claims`, `criteria`, `known_deviations`, `faults`, \
         `fault_controllers`, `soak`, `firmware`, `tune`"
    );
    assert!(
        err("[run]\nperiod_s = \"fast\"\n").starts_with("run.period_s (line 2): invalid type"),
        "{}",
        err("[run]\nperiod_s = \"fast\"\n")
    );
    assert!(
        err("[smc]\nlaw = \"tanh\"\n").starts_with("smc.law (line 2): unknown variant `tanh`"),
        "{}",
        err("[smc]\nlaw = \"tanh\"\n")
    );
    assert!(err("[plant.terrain.map.hexagons]\nx = 1\n").starts_with("plant.terrain.map"));
}

/// `[smc_ndo]` is the core's `SmcGains` read key by key plus `[smc_ndo.observer]`: an
/// unknown key is still refused with its name, a wrong type and a bad variant with the
/// key's path and line, and a good file sets every field it names.
#[test]
fn the_smc_ndo_table_refuses_what_the_core_types_do_not_have() {
    let e = err("[smc_ndo]\nlambda = 30.0\nlamda = 30.0\n");
    assert!(
        e.starts_with("smc_ndo")
            && e.contains("unknown field `lamda`, expected one of `boundary_layer`, `lambda`, `law`, `switching_gain`, `observer`"),
        "{e}"
    );
    let e = err("[smc_ndo]\nswitching_gain = \"fast\"\n");
    assert!(
        e.starts_with("smc_ndo.switching_gain (line 2): invalid type"),
        "{e}"
    );
    let e = err("[smc_ndo]\n\nlaw = \"tanh\"\n");
    assert!(
        e.starts_with("smc_ndo.law (line 3): unknown variant `tanh`"),
        "{e}"
    );
    let e = err("[smc_ndo.observer]\ngian = 1.0\n");
    assert!(
        e.starts_with("smc_ndo.observer.gian (line 2): unknown field"),
        "{e}"
    );
    let s = Scenario::from_toml_str(
        "[smc_ndo]\nlambda = 30.0\nlaw = \"sign\"\n[smc_ndo.observer]\ngain = 60.0\n",
    )
    .unwrap();
    assert_eq!(
        s.smc_ndo.smc,
        ndo_smc::SmcGains {
            lambda: 30.0,
            law: ndo_smc::SwitchingLaw::Sign,
            ..ndo_smc::SmcGains::paper()
        }
    );
    assert_eq!(s.smc_ndo.observer.gain, 60.0);
}

/// Found by fuzzing (`fuzz_targets/scenario.rs`): `toml` gives no message for a control
/// character in a comment, and the error read "(line 9): " with nothing after it.
#[test]
fn a_stray_control_character_is_named_with_its_line() {
    let e = Scenario::from_toml_str("[run]\n# period\u{b}s\nperiod_s = 1e-3\n").unwrap_err();
    assert_eq!(e.line, Some(2), "{e}");
    assert!(e.message.contains("U+000B"), "{e}");
}

#[test]
fn value_errors_name_path_and_line() {
    let cases = [
        (
            "presets = [\"paper-figures\", \"moon\"]\n",
            "presets[1] (line 1): unknown preset `moon`",
        ),
        (
            "controllers = [\"smc\", \"smc\"]\n",
            "controllers[1] (line 1): `smc` is listed twice",
        ),
        (
            "[run]\nduration_s = 4.0\n",
            "run.duration_s (line 2): must reach past the 5 s metrics window",
        ),
        (
            "[run]\nduration_s = 2e5\n",
            "run.duration_s (line 2): 200000000 periods is more than the 1000000 a run may have",
        ),
        (
            "\n[run]\nperiod_s = 0.0\n",
            "run.period_s (line 3): must be > 0",
        ),
        (
            "[smc]\nlambda = -1.0\n",
            "smc.lambda (line 2): must not be negative (robot preset `paper-figures`)",
        ),
        (
            "[pid_fwd]\nmode = \"forward\"\nbandwidth = -25.0\n",
            "pid_fwd.bandwidth (line 3): must not be negative",
        ),
        (
            "[smc_ndo_fixed.observer]\ngain = 50.0\ndiscretisation = \"forward-euler\"\n[run]\nperiod_s = 0.05\nduration_s = 40.0\n",
            "smc_ndo_fixed.observer.gain (line 2): times the period is outside",
        ),
        (
            "[outer_loop]\nky = 0.0\n",
            "outer_loop.ky (line 2): must be greater than zero",
        ),
        (
            "[reference]\nangular_rate = 0.0\n",
            "reference.angular_rate (line 2): must not be 0",
        ),
        (
            "[budget]\nstep_share = 1.5\n",
            "budget.step_share (line 2): must be <= 1",
        ),
        (
            "[studies.sweep]\nmass_factor = [1.3, 0.8]\n",
            "studies.sweep.mass_factor (line 2): lower bound above upper bound",
        ),
        (
            "[plant.sensor.speed_noise]\nstd_dev = -1.0\nseed = 3\n",
            "plant.sensor.speed_noise.std_dev (line 2): must be >= 0",
        ),
        (
            "presets = [\"tiny\"]\n[robots.tiny]\npreset = \"paper-table\"\ntrack_width = -0.1\n",
            "robots.tiny.track_width (line 4): must be > 0",
        ),
    ];
    for (src, want) in cases {
        let got = err(src);
        assert!(got.starts_with(want), "{src:?}\n got: {got}\nwant: {want}");
    }
}

#[test]
fn a_user_robot_is_the_model_and_the_plant() {
    let s = Scenario::from_toml_str(
        "presets = [\"heavy\"]\ncontrollers = [\"smc_ndo\"]\n[robots.heavy]\npreset = \"paper-table\"\nmass = 20.0\n",
    )
    .unwrap();
    let p = s.plant_config("heavy").unwrap();
    assert_eq!((p.robot.mass, p.robot.wheel_radius), (20.0, 0.03));
    assert_eq!(p.robot.mass_factor, 1.1);
    assert_eq!(crate::sim::law::nominal_params(&p.robot).mass, 20.0);
    assert!(
        s.plant_config("paper-figures").is_some(),
        "built-ins stay available"
    );
    assert!(s.plant_config("moon").is_none());
}

#[test]
fn missing_file_is_an_error_naming_it() {
    let e = Scenario::from_file(Path::new("/nonexistent/s.toml")).unwrap_err();
    assert_eq!(e.file.as_deref(), Some(Path::new("/nonexistent/s.toml")));
    assert!(
        e.to_string()
            .starts_with("/nonexistent/s.toml: (document): cannot read"),
        "{e}"
    );
}

#[test]
fn t_conv_uses_each_controllers_own_boundary_layer() {
    let s = Scenario::from_toml_str("[smc]\nboundary_layer = 0.25\n").unwrap();
    assert_eq!(s.boundary_layer(Controller::Smc), Some(0.25));
    assert_eq!(s.boundary_layer(Controller::SmcNdo), Some(0.1));
    assert_eq!(s.boundary_layer(Controller::Pid), None);
}
