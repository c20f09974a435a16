//! The estimator's bandwidth as a knob of the search on encoder counts: there only with an
//! encoder and a bandwidth-bearing estimator, its bounds checked by name, and a tuned file
//! read back by `evaluate` and `board-params`.

use crate::controller::Controller;
use crate::evaluate::{self, Selection, Set};
use crate::export::board::BoardParams;
use crate::scenario::{Scenario, TuneBounds};
use crate::test_util::scratch_dir;
use crate::tune::fixtures::{small_ensemble, tune_request};
use crate::tune::job::tune;
use crate::tune::space::{ESTIMATOR_BANDWIDTH_FIELD, Space, setting_toml};
use ndo_smc::EstimatorKind;

const TUNE: &str = include_str!("../../../../scenarios/tune.toml");

/// The committed counts scenarios and their resolutions.
const COUNTS: [(&str, u32); 3] = [
    (
        include_str!("../../../../scenarios/tune-counts-1440.toml"),
        1440,
    ),
    (
        include_str!("../../../../scenarios/tune-counts-4096.toml"),
        4096,
    ),
    (
        include_str!("../../../../scenarios/tune-counts-16384.toml"),
        16_384,
    ),
];

/// Two tuning and two held-out members, 6 s runs, at 4096 counts/rev.
fn small() -> String {
    let tune = "evaluations = 8\nnoise_std_dev = [0.0, 0.0]\nsat_frac_max = 0.01\n";
    small_ensemble(2, 2, tune) + "[plant.sensor.encoder]\ncounts_per_rev = 4096\n"
}

fn space(scenario: &Scenario, c: Controller) -> Space {
    Space::new(c, scenario.law_config(c), &TuneBounds::default()).with_estimator(
        scenario.estimator(),
        TuneBounds::default().estimator_bandwidth_or_default(scenario.run.period_s),
    )
}

#[test]
fn the_counts_scenarios_are_the_tune_scenario_with_an_encoder() {
    for (src, counts) in COUNTS {
        assert!(
            src.starts_with(TUNE),
            "{counts}: not scenarios/tune.toml plus lines"
        );
        let s = Scenario::from_toml_str(src).unwrap();
        let e = s.estimator().unwrap();
        assert_eq!(
            (e.counts_per_rev, e.kind),
            (counts, EstimatorKind::Observer)
        );
        assert_eq!(s.tune, Scenario::from_toml_str(TUNE).unwrap().tune);
    }
}

#[test]
fn the_bandwidth_is_a_knob_only_with_an_encoder_and_a_bandwidth() {
    let plain = Scenario::from_toml_str(TUNE).unwrap();
    let counts = Scenario::from_toml_str(COUNTS[1].0).unwrap();
    let difference = Scenario::from_toml_str(&format!(
        "{}\n[speed_estimator]\nkind = \"difference\"\n",
        small()
    ))
    .unwrap();
    for c in [Controller::Pid, Controller::Smc, Controller::SmcNdo] {
        let without = space(&plain, c);
        let with = space(&counts, c);
        let diff = space(&difference, c);
        assert!(!without.tunes_estimator() && !diff.tunes_estimator(), "{c}");
        assert_eq!(diff.dims(), without.dims(), "{c}");
        assert_eq!(with.dims(), without.dims() + 1, "{c}");
        let last = with.knobs.last().unwrap();
        assert_eq!(last.field, ESTIMATOR_BANDWIDTH_FIELD);
        assert_eq!(last.ln_bounds, [20f64.ln(), 500f64.ln()], "[20, 0.5/T_s]");
        // The search starts at the recommended bandwidth, 96 rad/s at 4096 counts/rev.
        assert_eq!(with.start().last().unwrap().exp().round(), 96.0);
        assert_eq!(without.setting(&without.start()).estimator, None);
        let mut x = with.start();
        *x.last_mut().unwrap() = 150f64.ln();
        let s = with.setting(&x);
        let e = s.estimator.unwrap();
        assert_eq!((e.counts_per_rev, e.kind), (4096, EstimatorKind::Observer));
        assert!((e.bandwidth - 150.0).abs() < 1e-3, "{e:?}");
        assert_eq!(
            s.law,
            with.law(&x),
            "the gains do not move with the bandwidth"
        );
    }
}

#[test]
fn estimator_bandwidth_bounds_errors_name_the_field() {
    for (bounds, path) in [
        ("[0.0, 100.0]", "tune.bounds.estimator_bandwidth[0]"),
        ("[200.0, 100.0]", "tune.bounds.estimator_bandwidth"),
        ("[20.0, 2500.0]", "tune.bounds.estimator_bandwidth[1]"),
        ("[20.0, nan]", "tune.bounds.estimator_bandwidth[1]"),
    ] {
        let src = format!("[tune]\n[tune.bounds]\nestimator_bandwidth = {bounds}\n");
        let e = Scenario::from_toml_str(&src).unwrap_err().to_string();
        assert!(e.starts_with(path), "{bounds}: {e}");
    }
    let ok =
        Scenario::from_toml_str("[tune.bounds]\nestimator_bandwidth = [30.0, 2000.0]\n").unwrap();
    let b = ok.tune.unwrap().bounds;
    assert_eq!(b.estimator_bandwidth_or_default(1e-3), [30.0, 2000.0]);
}

#[test]
fn a_tuned_bandwidth_round_trips_into_evaluate_and_board_params() {
    let dir = scratch_dir("tune-counts-e2e");
    let file = dir.join("small.toml");
    std::fs::write(&file, small()).unwrap();
    let t = tune(&tune_request(&file, &dir.join("tune"))).unwrap();
    let r = &t.record;
    assert_eq!(r.knobs.last().unwrap().0, ESTIMATOR_BANDWIDTH_FIELD);
    let w = &r.weights[0];
    // The search moved the bandwidth: it is a live knob, not a constant.
    let bandwidths: std::collections::BTreeSet<u64> = w
        .history
        .iter()
        .map(|s| s.gains.last().unwrap().to_bits())
        .collect();
    assert!(bandwidths.len() > 1, "{bandwidths:?}");
    let tuned_bw = w.tuned.gains[ESTIMATOR_BANDWIDTH_FIELD];
    assert_eq!(r.scenario_gains.gains[ESTIMATOR_BANDWIDTH_FIELD], 96.0);
    assert!(
        t.summary.contains(ESTIMATOR_BANDWIDTH_FIELD),
        "{}",
        t.summary
    );

    // The gains file sets [speed_estimator] with the tuned bandwidth, to the bit.
    let gains = dir.join("tune/gains.toml");
    let text = std::fs::read_to_string(&gains).unwrap();
    let g = evaluate::gains::read(&gains, Controller::SmcNdo).unwrap();
    let se = g.speed_estimator.unwrap_or_else(|| panic!("{text}"));
    assert_eq!(se.bandwidth.map(f64::from), Some(tuned_bw), "{text}");
    assert_eq!(se.kind, EstimatorKind::Observer);

    // evaluate reads it back: the held-out means of tune.json, bit for bit.
    let p = evaluate::prepare(&evaluate::Request {
        scenario: Some(file.clone()),
        controller: Controller::SmcNdo,
        gains: Some(gains.clone()),
        selection: Selection::HeldOut,
        shard: None,
        out: dir.join("eval"),
    })
    .unwrap();
    let held = evaluate::run(&p, None, &dir.join("eval")).unwrap().summary[0];
    assert_eq!(held.set, Set::HeldOut);
    assert_eq!(
        (held.dev_rms_mean, held.hf_u_mean),
        (w.tuned.held_out.dev_rms, w.tuned.held_out.hf_u)
    );

    // board-params writes that bandwidth into the board's [encoder] table.
    let mut scenario = Scenario::from_file(&file).unwrap();
    evaluate::gains::apply(&mut scenario, &gains, Controller::SmcNdo).unwrap();
    let board = BoardParams::of(&scenario, "paper-figures").unwrap();
    let enc = board.encoder.unwrap();
    assert_eq!(
        (f64::from(enc.bandwidth), enc.counts_per_rev),
        (tuned_bw, 4096)
    );
    assert_eq!(f64::from(board.gains.lambda), w.tuned.gains["lambda"]);

    // Without an encoder the file's [speed_estimator] has nothing to read: named.
    let mut plain = Scenario::from_toml_str(TUNE).unwrap();
    let e = evaluate::gains::apply(&mut plain, &gains, Controller::SmcNdo).unwrap_err();
    assert!(e.to_string().contains("speed_estimator"), "{e}");
}

#[test]
fn without_an_estimator_the_gains_file_has_no_estimator_table() {
    let s = Scenario::from_toml_str(TUNE).unwrap();
    let sp = space(&s, Controller::SmcNdo);
    let setting = sp.setting(&sp.start());
    let text = setting_toml(Controller::SmcNdo, &setting.law, None, "h");
    assert!(!text.contains("speed_estimator"), "{text}");
}
