//! A user's scenario: its own criteria, a loop that cannot see, and the sections it may
//! leave out, through the library's whole run.

use clap::Parser;
use ndo_smc_sil::cli::Cli;
use ndo_smc_sil::run;

fn run_scenario(name: &str, toml: &str, extra: &[&str]) -> run::Outcome {
    let dir = std::env::temp_dir().join(format!("ndo-smc-sections-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("s.toml");
    std::fs::write(&file, toml).unwrap();
    let out = dir.join("out");
    let mut args = vec![
        "ndo-smc-sil",
        "--scenario",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    run::run(&Cli::try_parse_from(args).unwrap()).unwrap()
}

const SHORT: &str = "presets = [\"paper-table\"]\ncontrollers = [\"smc\", \"smc_ndo\"]\n\
                     [run]\nduration_s = 6.0\n[outputs]\nfigures = false\nreplay = false\n";

#[test]
fn a_blind_loop_fails_check_and_says_when_and_what() {
    // The reference 20 km away is beyond the outer loop's plausible positions: every
    // period is rejected and the robot never moves.
    let o = run_scenario(
        "blind",
        &format!("{SHORT}[reference]\ncenter = [20000.0, 0.0]\n[initial]\nx = 4.0\ny = 2.0\n"),
        &[],
    );
    let line = o
        .failures
        .iter()
        .find(|f| f.contains("loop.rejected_inputs fails"))
        .unwrap_or_else(|| panic!("{:?}", o.failures));
    assert!(line.contains("6000 of 6000 periods"), "{line}");
    assert!(line.contains("reference_pose"), "{line}");
}

#[test]
fn own_criteria_are_enforced_and_the_paper_claims_left_out() {
    let criteria = "[[criteria]]\nname = \"accurate\"\nmetric = \"dev_max\"\ncontroller = \"smc_ndo\"\nmax = 5e-3\n\
                    [[criteria]]\nname = \"impossible\"\nmetric = \"dev_max\"\ncontroller = \"smc_ndo\"\nmax = 1e-9\n";
    let o = run_scenario("criteria", &format!("{SHORT}{criteria}"), &[]);
    assert!(o.report.presets[0].claims.is_empty(), "no paper claims");
    let ids: Vec<&str> = o.failures.iter().map(String::as_str).collect();
    assert_eq!(ids.len(), 1, "{ids:?}");
    assert!(
        ids[0].starts_with("paper-table/smc_ndo: criterion.impossible fails"),
        "{ids:?}"
    );
    let found: Vec<&str> = o.report.all_findings().map(|f| f.id.as_str()).collect();
    assert!(found.contains(&"criterion.accurate"), "{found:?}");
    // No [soak], [studies] or [[faults]] in the file: none ran.
    assert!(o.soak.is_none());
    assert!(
        !found
            .iter()
            .any(|id| id.starts_with("fault.") || id.starts_with("soak."))
    );
}

#[test]
fn the_soak_runs_when_listed_and_no_soak_skips_it() {
    let soak = "[soak]\nduration_s = 14.0\nwindow_s = 7.0\ncontrollers = [\"smc_ndo\"]\n";
    let o = run_scenario("soak-on", &format!("{SHORT}{soak}"), &["--no-studies"]);
    assert_eq!(o.soak.as_ref().map(|s| s.runs.len()), Some(1));
    let o = run_scenario("soak-off", &format!("{SHORT}{soak}"), &["--no-soak"]);
    assert!(o.soak.is_none());
}

#[test]
fn a_starter_scenario_for_a_40_kg_robot_runs_as_written_and_passes_its_criteria() {
    let dir = std::env::temp_dir().join(format!("ndo-smc-starter-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("mybot.toml");
    let _ = std::fs::remove_file(&file);
    let new = |extra: &[&str]| {
        let mut args = vec![
            "ndo-smc-sil",
            "new",
            "--mass",
            "40",
            "--yaw-inertia",
            "1.6",
            "--wheel-radius",
            "0.08",
            "--track-width",
            "0.4",
            "--path",
            "waypoints",
            "--out",
        ];
        args.push(file.to_str().unwrap());
        args.extend_from_slice(extra);
        let cli = Cli::try_parse_from(args).unwrap();
        let Some(ndo_smc_sil::cli::Command::New(a)) = cli.command else {
            panic!("not new");
        };
        run::write_starter(&a)
    };
    new(&[]).unwrap();
    let e = new(&[]).unwrap_err().to_string();
    assert!(e.contains("exists (--force overwrites it)"), "{e}");
    new(&["--force"]).unwrap();
    let out = dir.join("out");
    let cli = Cli::try_parse_from([
        "ndo-smc-sil",
        "--scenario",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ])
    .unwrap();
    let o = run::run(&cli).unwrap();
    assert!(o.failures.is_empty(), "{:?}", o.failures);
    let criteria = o
        .report
        .all_findings()
        .filter(|f| f.id.starts_with("criterion."))
        .count();
    assert_eq!(criteria, 2);
}
