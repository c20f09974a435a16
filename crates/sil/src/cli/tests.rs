//! Parsing: the defaults, every subcommand's arguments, and bad values refused by name.

use super::*;

fn parse(args: &[&str]) -> Result<Cli, clap::Error> {
    Cli::try_parse_from(std::iter::once("ndo-smc-sil").chain(args.iter().copied()))
}

#[test]
fn defaults() {
    let c = parse(&[]).unwrap();
    assert_eq!(c.out, PathBuf::from("target/sil"));
    assert_eq!(c.selected.runs, 200);
    assert!(!c.check && !c.bless && !c.no_studies && !c.soak);
    assert!(
        c.selected.controllers.is_empty()
            && c.selected.presets.is_empty()
            && c.selected.scenario.is_none()
    );
}

#[test]
fn repeated_selections() {
    let c = parse(&[
        "--controller",
        "smc",
        "--controller",
        "smc_ndo_fixed",
        "--preset",
        "paper-table",
        "--runs",
        "7",
        "--out",
        "x",
        "--check",
        "--no-studies",
    ])
    .unwrap();
    assert_eq!(
        c.selected.controllers,
        vec![Controller::Smc, Controller::SmcNdoFixed]
    );
    assert_eq!(c.selected.presets, vec!["paper-table".to_string()]);
    assert_eq!(
        (c.selected.runs, c.out, c.check, c.no_studies),
        (7, PathBuf::from("x"), true, true)
    );
}

#[test]
fn bad_values_are_rejected_with_the_argument_named() {
    let e = parse(&["--controller", "lqr"]).unwrap_err().to_string();
    assert!(e.contains("--controller") && e.contains("smc_ndo"), "{e}");
    let e = parse(&["--runs", "0"]).unwrap_err().to_string();
    assert!(e.contains("--runs"), "{e}");
    assert!(parse(&["--runs", "-3"]).is_err());
}

#[test]
fn sweep_and_merge_take_a_shard_and_parts() {
    let c = parse(&["sweep", "--runs", "6", "--shard", "2/3", "--out", "p"]).unwrap();
    let Some(Command::Sweep(a)) = c.command else {
        panic!("{c:?}")
    };
    assert_eq!(a.shard, Some(Shard { index: 2, count: 3 }));
    assert_eq!((a.selected.runs, a.out), (6, PathBuf::from("p")));
    let c = parse(&["merge", "b.json", "a.json", "--out", "m"]).unwrap();
    let Some(Command::Merge(a)) = c.command else {
        panic!("{c:?}")
    };
    assert_eq!(a.parts, [PathBuf::from("b.json"), PathBuf::from("a.json")]);
    for bad in ["4/4", "5/4", "a/b", "3"] {
        let e = parse(&["sweep", "--shard", bad]).unwrap_err().to_string();
        assert!(e.contains("--shard"), "{bad}: {e}");
    }
    assert!(parse(&["merge"]).is_err(), "merge needs parts");
}

#[test]
fn new_names_the_option_of_a_bad_number_in_either_spelling() {
    for args in [
        &["new", "--mass=-12"][..],
        &["new", "--mass", "-12"],
        &["new", "--mass", "0"],
    ] {
        let e = parse(args).unwrap_err().to_string();
        assert!(e.contains("--mass") && e.contains("> 0"), "{args:?}: {e}");
    }
    let e = parse(&["new", "--waypoints", "0,0", "2", "--speed", "1"]).unwrap_err();
    assert!(e.to_string().contains("--waypoints"), "{e}");
    let c = parse(&[
        "new",
        "--waypoints",
        "0,0",
        "2,0",
        "2,1.5",
        "--speed",
        "0.4",
    ])
    .unwrap();
    let Some(Command::New(a)) = c.command else {
        panic!("{c:?}")
    };
    let flat =
        |a: &NewArgs| -> Vec<[f64; 2]> { a.waypoints.iter().flat_map(|p| p.0.clone()).collect() };
    assert_eq!(flat(&a), [[0.0, 0.0], [2.0, 0.0], [2.0, 1.5]]);
    assert_eq!(a.speed, Some(0.4));
    let c = parse(&["new", "--waypoints=-1,0 2,0;2,1.5", "--speed", "0.4"]).unwrap();
    let Some(Command::New(a)) = c.command else {
        panic!("{c:?}")
    };
    assert_eq!(flat(&a), [[-1.0, 0.0], [2.0, 0.0], [2.0, 1.5]]);
}

#[test]
fn evaluate_arguments_are_parsed_and_checked() {
    let c = parse(&[
        "evaluate",
        "--controller",
        "smc",
        "--gains",
        "g.toml",
        "--set",
        "all",
        "--shard",
        "1/3",
    ])
    .unwrap();
    let Some(Command::Evaluate(a)) = c.command else {
        panic!("not evaluate: {c:?}");
    };
    let r = a.request();
    assert_eq!(
        (r.controller, r.gains, r.selection, r.shard),
        (
            Controller::Smc,
            Some(PathBuf::from("g.toml")),
            Selection::All,
            Some(Shard { index: 1, count: 3 })
        )
    );
    let c = parse(&["evaluate", "--controller", "smc_ndo"]).unwrap();
    let Some(Command::Evaluate(a)) = c.command else {
        panic!("not evaluate: {c:?}");
    };
    assert_eq!(
        (a.selection, a.out),
        (Selection::HeldOut, PathBuf::from("target/evaluate"))
    );
    let e = parse(&["evaluate", "--controller", "smc", "--set", "held_out"]).unwrap_err();
    assert!(e.to_string().contains("--set"), "{e}");
    assert!(parse(&["evaluate"]).is_err(), "--controller is required");
}

#[test]
fn tune_arguments_are_parsed_and_checked() {
    let c = parse(&[
        "tune",
        "--controller",
        "smc",
        "--seed",
        "5",
        "--evaluations",
        "40",
        "--weight",
        "0.5",
        "--weight",
        "2",
        "--noise-std-dev",
        "0.01",
    ])
    .unwrap();
    let Some(Command::Tune(t)) = c.command else {
        panic!("not tune: {c:?}");
    };
    let r = t.request();
    assert_eq!(
        (
            r.controller,
            r.seed,
            r.evaluations,
            r.weights,
            r.noise_std_dev
        ),
        (
            Controller::Smc,
            Some(5),
            Some(40),
            vec![0.5, 2.0],
            Some(0.01)
        )
    );
    assert_eq!(r.out, PathBuf::from("target/tune"));
    let e = parse(&["tune", "--controller", "smc", "--weight=-1"]).unwrap_err();
    assert!(e.to_string().contains("--weight"), "{e}");
    let e = parse(&["tune", "--controller", "smc", "--evaluations", "0"]).unwrap_err();
    assert!(e.to_string().contains("--evaluations"), "{e}");
    assert!(parse(&["tune"]).is_err(), "--controller is required");
}
