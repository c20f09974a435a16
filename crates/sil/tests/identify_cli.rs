//! `ndo-smc-sil excite` and `ndo-smc-sil identify`, as a user runs them.

mod common;

use common::sil;

#[test]
fn excite_records_a_log_that_identify_turns_into_a_robot_table() {
    let dir = std::env::temp_dir().join(format!("ndo-smc-sil-identify-cli-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let (profile, log, out) = (dir.join("p.csv"), dir.join("log.csv"), dir.join("out"));
    let run = sil(&[
        "excite",
        "--duration",
        "15",
        "--write-profile",
        profile.to_str().unwrap(),
        "--log",
        log.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(profile.is_file() && log.is_file());
    let run = sil(&[
        "identify",
        "--log",
        log.to_str().unwrap(),
        "--geometry",
        "0.05,0.05",
        "--name",
        "paperbot",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    for row in ["mass m", "yaw inertia I", "viscous friction b_w", "R²"] {
        assert!(stdout.contains(row), "{row}: {stdout}");
    }
    let snippet = std::fs::read_to_string(out.join("robot.toml")).unwrap();
    assert!(snippet.contains("[robots.paperbot]"), "{snippet}");

    // A log without a torque column: exit 1, the column named.
    let text = std::fs::read_to_string(&log).unwrap();
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, text.replacen("tau_l_nm", "torque_left", 1)).unwrap();
    let run = sil(&[
        "identify",
        "--log",
        bad.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(run.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains("missing column `tau_l_nm`"), "{stderr}");
}
