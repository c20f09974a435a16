//! The binary, as a user runs it.

mod common;

use common::sil;

#[test]
fn a_bad_scenario_is_rejected_with_path_and_line_before_anything_runs() {
    let dir = std::env::temp_dir().join(format!("ndo-smc-sil-cli-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("bad.toml");
    std::fs::write(
        &file,
        "presets = [\"paper-figures\"]\n\n[smc]\nlambda = -1.0\n",
    )
    .unwrap();
    let out_dir = dir.join("out");
    let out = sil(&[
        "--scenario",
        file.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("smc.lambda (line 4): must not be negative"),
        "{err}"
    );
    assert!(!out_dir.exists(), "nothing written");
}

#[test]
fn bad_arguments_fail_with_usage() {
    let out = sil(&["--controller", "lqr"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("invalid value 'lqr'"), "{err}");
}

#[test]
fn help_lists_every_option() {
    let out = sil(&["--help"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    for opt in [
        "--out",
        "--check",
        "--bless",
        "--scenario",
        "--controller",
        "--preset",
        "--runs",
        "--no-studies",
    ] {
        assert!(text.contains(opt), "help lacks {opt}");
    }
}

fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("ndo-smc-sil-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

#[test]
fn an_unknown_preset_is_rejected_before_anything_runs() {
    let out_dir = scratch("moon");
    let out = sil(&["--preset", "moon", "--out", out_dir.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--preset moon: the scenario runs paper-figures, paper-table"),
        "{err}"
    );
    assert!(!out_dir.exists());
}

#[test]
fn check_passes_where_every_claim_holds_and_writes_every_output() {
    let out_dir = scratch("check-ok");
    let out = sil(&[
        "--preset",
        "paper-table",
        "--no-studies",
        "--scheduling-check",
        "--check",
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout
            .lines()
            .any(|l| l.starts_with("paper-table") && l.contains(" smc_ndo_fixed ")),
        "{stdout}"
    );
    for f in [
        "metrics.json",
        "findings.json",
        "report.md",
        "paper-table/smc_ndo.csv",
        "paper-table/fig08_deviation.svg",
        "replay/paper-table-smc_ndo_fixed.bin",
        "replay/index.json",
    ] {
        assert!(out_dir.join(f).is_file(), "{f}");
    }
    let report = std::fs::read_to_string(out_dir.join("report.md")).unwrap();
    assert!(report.contains("all 5 traces bit-identical"), "{report}");
    assert!(!report.contains("❌"), "nothing fails on paper-table");
}

#[test]
fn check_fails_on_a_failing_claim_and_names_it() {
    // The reference scenario's one known deviation, in a user scenario that judges the
    // paper's claims but does not list it: an unlisted failing claim must fail --check.
    let out_dir = scratch("check-fail");
    let scenario = out_dir.join("unlisted.toml");
    std::fs::create_dir_all(&out_dir).unwrap();
    std::fs::write(
        &scenario,
        "presets = [\"paper-figures\"]\ncontrollers = [\"pid_fwd\"]\npaper_claims = true\n",
    )
    .unwrap();
    let out = sil(&[
        "--scenario",
        scenario.to_str().unwrap(),
        "--no-studies",
        "--check",
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("paper-figures: pid_fwd_steady_deviation_order_0_1m fails"),
        "{err}"
    );
    assert!(
        out_dir.join("report.md").is_file(),
        "outputs are written before failing"
    );
}

#[test]
fn check_accepts_the_listed_known_deviation_and_reports_it() {
    let out_dir = scratch("check-known");
    let out = sil(&[
        "--preset",
        "paper-figures",
        "--controller",
        "pid_fwd",
        "--no-studies",
        "--check",
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    let report = std::fs::read_to_string(out_dir.join("report.md")).unwrap();
    assert!(
        report.contains("⚠️ known deviation (`pid_fwd_steady_deviation_order_0_1m`)"),
        "{report}"
    );
    assert!(
        report.contains("**Known deviation** `pid_fwd_steady"),
        "{report}"
    );
}

#[test]
fn soak_alone_writes_only_its_files_and_check_pins_known_deviations() {
    let out_dir = scratch("soak");
    std::fs::create_dir_all(&out_dir).unwrap();
    // Windows of six laps (6 · 2π/0.4 s, rounded to the period): the d̂ mean depends on the
    // terrain mix of a window, so short windows must hold whole laps to be comparable.
    let short = "presets = [\"paper-figures\"]\ncontrollers = [\"smc_ndo\"]\n\
                 [soak]\nduration_s = 188.496\nwindow_s = 94.248\ncontrollers = [\"smc_ndo\"]\n";
    let scenario = out_dir.join("short.toml");
    std::fs::write(&scenario, short).unwrap();
    let run = |file: &std::path::Path, out: &std::path::Path| {
        sil(&[
            "--soak",
            "--check",
            "--scenario",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
    };
    let out = run(&scenario, &out_dir.join("a"));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("smc_ndo") && stdout.contains("passes"),
        "{stdout}"
    );
    let mut files: Vec<String> = std::fs::read_dir(out_dir.join("a"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    assert_eq!(files, ["soak.json", "soak.md"]);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("a/soak.json")).unwrap())
            .unwrap();
    assert_eq!(json["runs"][0]["windows"].as_array().unwrap().len(), 2);

    // A check listed as a known deviation that holds must fail --check, naming it.
    let listed = out_dir.join("listed.toml");
    std::fs::write(
        &listed,
        format!(
            "{short}[[known_deviations]]\npreset = \"paper-figures\"\n\
             claim = \"soak.deviation_rms\"\nreason = \"test\"\n"
        ),
    )
    .unwrap();
    let out = run(&listed, &out_dir.join("b"));
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(
            "paper-figures/smc_ndo: soak.deviation_rms is listed in known_deviations but now holds"
        ),
        "{err}"
    );
}
