//! Scenario files as a user writes them: errors carry the field path and the line,
//! and a valid partial file keeps the reference values for everything it leaves out.

use ndo_smc_sil::plan::Plan;
use ndo_smc_sil::scenario::Scenario;

/// The first error a run reports before it starts: ranges (the scenario), then the
/// controllers' builders (the plan).
fn err(src: &str) -> String {
    Scenario::from_toml_str(src)
        .and_then(|s| Plan::new(&s, &[], &[]).map(|_| ()))
        .unwrap_err()
        .to_string()
}

#[test]
fn bad_values_name_path_and_line() {
    let src = "presets = [\"paper-figures\"]\n\n[plant.terrain]\n[[plant.terrain.regions]]\nname = \"ice\"\nmu_rr = -0.1\nc_v = 0.0\nsigma_f = 0.0\n";
    assert_eq!(
        err(src),
        "plant.terrain.regions[0].mu_rr (line 6): must be >= 0"
    );
    let src = "[robots.heavy]\npreset = \"paper-figures\"\nmass = 0.0\n\n[run]\nperiod_s = 0.001\n\npresets = []\n";
    // `presets` after [run] belongs to the run table: an unknown field there.
    assert!(
        err(src).starts_with("run.presets (line 8): unknown field `presets`"),
        "{}",
        err(src)
    );
    let src = "presets = [\"heavy\"]\n[robots.heavy]\npreset = \"paper-figures\"\nmass = 0.0\n";
    assert_eq!(err(src), "robots.heavy.mass (line 4): must be > 0");
    let src = "[smc_ndo.observer]\ngain = 0.0\n";
    assert!(
        err(src).starts_with("smc_ndo.observer.gain (line 2):"),
        "{}",
        err(src)
    );
    let src = "controllers = [\"smc\", \"lqr\"]\n";
    assert!(
        err(src).contains("controllers[1] (line 1): unknown variant `lqr`"),
        "{}",
        err(src)
    );
}

#[test]
fn a_bad_file_names_the_file() {
    let dir = std::env::temp_dir().join(format!("ndo-smc-tests-scenario-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("s.toml");
    std::fs::write(&file, "[run]\nduration_s = 40.0005\n").unwrap();
    let e = Scenario::from_file(&file).unwrap_err().to_string();
    assert!(
        e.starts_with(&format!(
            "{}: run.duration_s (line 2): must be a whole number of periods",
            file.display()
        )),
        "{e}"
    );
}

#[test]
fn a_partial_file_keeps_the_reference_for_the_rest() {
    let s = Scenario::from_toml_str("[smc]\nswitching_gain = 60.0\n").unwrap();
    let reference = Scenario::reference().unwrap();
    assert_eq!(s.smc.switching_gain, 60.0);
    assert_eq!(s.smc.lambda, reference.smc.lambda);
    assert_eq!(s.presets, reference.presets);
    assert_eq!(s.plant, reference.plant);
}
