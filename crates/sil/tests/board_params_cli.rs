//! `ndo-smc-sil board-params --gains` as a user runs it after `tune` on encoder counts: the
//! tuned estimator bandwidth reaches the board's `[encoder]` table.

mod common;

use common::sil;

const GAINS: &str = "[smc_ndo]\nlambda = 31.5\nswitching_gain = 6.0\nboundary_layer = 0.2\n\
                     [smc_ndo.observer]\ngain = 64.0\n\
                     [speed_estimator]\nkind = \"observer\"\nbandwidth = 123.25\n";

#[test]
fn a_gains_file_with_a_tuned_estimator_sets_the_boards_encoder_bandwidth() {
    let dir = std::env::temp_dir().join(format!("ndo-smc-sil-board-cli-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let scenario = dir.join("counts.toml");
    std::fs::write(&scenario, "[plant.sensor.encoder]\ncounts_per_rev = 4096\n").unwrap();
    let gains = dir.join("gains.toml");
    std::fs::write(&gains, GAINS).unwrap();
    let board = dir.join("board.toml");
    let arg = |p: &std::path::Path| p.to_str().unwrap().to_owned();
    let out = sil(&[
        "board-params",
        "--preset",
        "paper-figures",
        "--scenario",
        &arg(&scenario),
        "--gains",
        &arg(&gains),
        "--out",
        &arg(&board),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let t: toml::Table = toml::from_str(&std::fs::read_to_string(&board).unwrap()).unwrap();
    assert_eq!(t["encoder"]["bandwidth"].as_float(), Some(123.25), "{t}");
    assert_eq!(t["encoder"]["counts_per_rev"].as_integer(), Some(4096));
    assert_eq!(t["gains"]["lambda"].as_float(), Some(31.5));

    // The reference scenario fits no encoder: the estimator table is refused by name.
    let out = sil(&[
        "board-params",
        "--preset",
        "paper-figures",
        "--gains",
        &arg(&gains),
        "--out",
        &arg(&dir.join("no.toml")),
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("speed_estimator"), "{err}");
}
