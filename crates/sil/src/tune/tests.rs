//! The tuner: `[tune]` checks, draws, bounds, cost and constraints, the search's
//! determinism, and one small tuning end to end.

use super::cost::{Constraints, INFEASIBLE, Normaliser, Violation, score};
use super::ensemble::memo::Memo;
use super::ensemble::{Ensemble, Outcome, draw, draws};
use super::job::tune;
use super::optimise::{Settings, best, minimise};
use super::space::{Space, gains_toml};
use crate::controller::Controller;
use crate::plan::Plan;
use crate::scenario::{LawConfig, Scenario, TuneBounds, TuneSection};
use crate::sim::closed_loop::simulate;
use crate::sim::law::LawFactory;
use crate::sim::path::Trajectory;
use crate::test_util::{scratch_dir, zero_metrics};
use crate::verdict::metrics::Metrics;

fn tune_err(section: &str) -> String {
    Scenario::from_toml_str(&format!("[tune]\n{section}"))
        .unwrap_err()
        .to_string()
}

#[test]
fn tune_section_errors_name_the_field() {
    for (src, path) in [
        ("tuning_members = 0\n", "tune.tuning_members"),
        ("held_out_members = 0\n", "tune.held_out_members"),
        ("mass_factor = [0.0, 1.0]\n", "tune.mass_factor[0]"),
        ("inertia_factor = [1.2, 1.0]\n", "tune.inertia_factor"),
        ("noise_std_dev = [-0.1, 0.0]\n", "tune.noise_std_dev[0]"),
        ("evaluations = 0\n", "tune.evaluations"),
        ("weights = []\n", "tune.weights"),
        ("weights = [1.0, -2.0]\n", "tune.weights[1]"),
        ("t_conv_max_s = 0.0\n", "tune.t_conv_max_s"),
        ("sat_frac_max = 1.0\n", "tune.sat_frac_max"),
        ("duration_s = 4.0\n", "tune.duration_s"),
        ("duration_s = 10.0005\n", "tune.duration_s"),
        ("preset = \"nobody\"\n", "tune.preset"),
        (
            "[tune.bounds]\nlambda = [0.0, 3.0]\n",
            "tune.bounds.lambda[0]",
        ),
        (
            "[tune.bounds]\nobserver_gain = [9.0, 3.0]\n",
            "tune.bounds.observer_gain",
        ),
        (
            "[[tune.paths]]\nkind = \"circle\"\nradius = -1.0\n",
            "tune.paths[0].radius",
        ),
    ] {
        let e = tune_err(src);
        assert!(e.starts_with(path), "{src}: {e}");
    }
    assert!(tune_err("seeds = 3\n").contains("unknown field `seeds`"));
    let ok = Scenario::from_toml_str("[tune]\nseed = 4\n").unwrap();
    assert_eq!(ok.tune.unwrap().seed, 4);
    assert_eq!(Scenario::reference().unwrap().tune, None);
}

#[test]
fn the_shipped_tune_scenario_is_valid() {
    let src = include_str!("../../../../scenarios/tune.toml");
    let s = Scenario::from_toml_str(src).unwrap();
    let t = s.tune.unwrap();
    assert_eq!((t.tuning_members, t.paths.len()), (16, 2));
}

fn section(n_paths: usize) -> TuneSection {
    let path = crate::scenario::ReferenceSection::default();
    TuneSection {
        mass_factor: [0.9, 1.1],
        inertia_factor: [1.0, 1.2],
        noise_std_dev: [0.0, 0.01],
        paths: vec![path; n_paths],
        ..TuneSection::default()
    }
}

#[test]
fn draws_are_in_range_seeded_and_stable_by_index() {
    let s = section(3);
    let a = draws(&s, 40);
    assert_eq!(a, draws(&s, 40));
    // A member's draw does not depend on how many follow it.
    assert_eq!(a[..10], draws(&s, 10)[..]);
    for (i, d) in a.iter().enumerate() {
        assert_eq!((d.index, d.path), (i, i % 3));
        assert!((0.9..=1.1).contains(&d.mass_factor), "{d:?}");
        assert!((1.0..=1.2).contains(&d.inertia_factor), "{d:?}");
        assert!((0.0..=0.01).contains(&d.noise_std_dev), "{d:?}");
    }
    let seeds: std::collections::BTreeSet<u64> = a.iter().map(|d| d.terrain_seed).collect();
    assert_eq!(seeds.len(), 40, "every member has its own terrain");
    let other = draws(&TuneSection { seed: 7, ..s }, 40);
    assert_ne!(a[0], other[0]);
}

/// A member is found by seeking: its draw is the one a single pass over the stream,
/// five outputs per member in index order, gives it; and it is built from that draw.
#[test]
fn a_members_draw_is_the_streams_whatever_the_order() {
    let s = section(2);
    let mut rng = ndo_smc_plant::SplitMix64::new(s.seed);
    let within = |[lo, hi]: [f64; 2], u: f64| lo + (hi - lo) * u;
    for i in 0..60 {
        let (terrain, sensor) = (rng.next_u64(), rng.next_u64());
        let mass = within(s.mass_factor, rng.uniform());
        let inertia = within(s.inertia_factor, rng.uniform());
        let noise = within(s.noise_std_dev, rng.uniform());
        let d = draw(&s, i);
        assert_eq!(
            (
                d.terrain_seed,
                d.sensor_seed,
                d.mass_factor,
                d.inertia_factor,
                d.noise_std_dev
            ),
            (terrain, sensor, mass, inertia, noise),
            "member {i}"
        );
    }
    let scenario = Scenario::from_toml_str(&small()).unwrap();
    let e = Ensemble::new(&scenario, scenario.tune.as_ref().unwrap()).unwrap();
    assert_eq!(e.len(), 3);
    let m = e.member(2).unwrap();
    assert_eq!(Some(m.draw), e.draw(2));
    assert_eq!(m.setup.plant.seed, m.draw.terrain_seed);
    assert_eq!(m.setup.plant.robot.mass_factor, m.draw.mass_factor);
    assert!(e.member(3).is_none() && e.draw(3).is_none());
    let law = e.scenario_law(Controller::SmcNdo);
    assert!(e.evaluate(3, Controller::SmcNdo, &law).is_err());
}

#[test]
fn the_space_keeps_every_gain_within_its_bounds() {
    let bounds = TuneBounds::default();
    let base = Scenario::default().law_config(Controller::SmcNdo);
    let space = Space::new(Controller::SmcNdo, base, &bounds);
    assert_eq!(space.dims(), 4);
    // The start is the scenario's gains, where they are inside the bounds.
    let start: Vec<f64> = space.values(&space.law(&space.start()));
    assert_eq!(start, vec![25.0, 12.0, f64::from(0.1f32), 50.0]);
    let (inside, moved) = space.project(&[100.0, -100.0, f64::NAN, 0.0]);
    let v = space.values(&space.law(&inside));
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-6 * b;
    assert!(
        close(v[0], 400.0) && close(v[1], 0.01) && close(v[2], 0.005),
        "{v:?}"
    );
    assert!(close(v[3], 1.0), "{v:?}");
    assert!(moved > 1e4, "{moved}");
    let (same, zero) = space.project(&space.start());
    assert_eq!((same, zero), (space.start(), 0.0));
    assert_eq!(
        Space::new(
            Controller::Pid,
            Scenario::default().law_config(Controller::Pid),
            &bounds
        )
        .dims(),
        1
    );
    assert_eq!(
        Space::new(
            Controller::Smc,
            Scenario::default().law_config(Controller::Smc),
            &bounds
        )
        .dims(),
        3
    );
}

#[test]
fn tuned_gains_read_back_as_a_scenario_and_a_plan() {
    let bounds = TuneBounds::default();
    for c in [Controller::SmcNdo, Controller::Smc, Controller::Pid] {
        let space = Space::new(c, Scenario::default().law_config(c), &bounds);
        let x: Vec<f64> = (0..space.dims()).map(|i| 0.37 * i as f64 + 0.11).collect();
        let law = space.law(&x);
        let text = gains_toml(c, &law, "test\nheader");
        let s = Scenario::from_toml_str(&text).unwrap_or_else(|e| panic!("{text}\n{e}"));
        assert_eq!(s.law_config(c), law, "{text}");
        Plan::new(&s, &[], &[c]).unwrap();
    }
}

fn ran(dev_rms: f64, hf_u: f64) -> Outcome {
    Outcome::Ran(Metrics {
        dev_rms,
        hf_u,
        t_conv: Some(1.0),
        ..zero_metrics()
    })
}

const LIMITS: Constraints = Constraints {
    t_conv_max_s: 10.0,
    sat_frac_max: 0.0,
};

#[test]
fn the_cost_is_normalised_means_and_the_normaliser_scores_one_plus_w() {
    let base = [ran(2e-4, 0.4), ran(4e-4, 0.2)];
    let norm = Normaliser::of(&base).unwrap();
    assert!((norm.dev_rms - 3e-4).abs() < 1e-18 && (norm.hf_u - 0.3).abs() < 1e-15);
    let s = score(&base, &norm, 2.0, &LIMITS);
    assert!((s.cost - 3.0).abs() < 1e-12 && s.feasible, "{s:?}");
    // Half the error and a third of the activity: 0.5 + 2/3.
    let better = [ran(1e-4, 0.1), ran(2e-4, 0.1)];
    let s = score(&better, &norm, 1.0, &LIMITS);
    assert!((s.cost - (0.5 + 1.0 / 3.0)).abs() < 1e-12, "{s:?}");
    assert_eq!(Normaliser::of(&[ran(0.0, 0.1)]), None);
    assert_eq!(Normaliser::of(&[Outcome::Rejected]), None);
}

#[test]
fn constraints_reject_saturation_slow_convergence_and_non_finite_metrics() {
    let with = |f: &dyn Fn(&mut Metrics)| {
        let mut m = Metrics {
            dev_rms: 1e-4,
            hf_u: 0.1,
            t_conv: Some(1.0),
            ..zero_metrics()
        };
        f(&mut m);
        Outcome::Ran(m)
    };
    let cases: [(Outcome, Option<Violation>); 6] = [
        (with(&|_| {}), None),
        (with(&|m| m.sat_frac = 1e-5), Some(Violation::Saturates)),
        (with(&|m| m.t_conv = None), Some(Violation::SlowConvergence)),
        (
            with(&|m| m.t_conv = Some(10.5)),
            Some(Violation::SlowConvergence),
        ),
        (with(&|m| m.hf_u = f64::NAN), Some(Violation::NotFinite)),
        (Outcome::Rejected, Some(Violation::Rejected)),
    ];
    for (o, v) in &cases {
        assert_eq!(LIMITS.violation(o), *v, "{o:?}");
    }
    let tolerant = Constraints {
        sat_frac_max: 1e-4,
        ..LIMITS
    };
    assert_eq!(tolerant.violation(&cases[1].0), None);
    let norm = Normaliser {
        dev_rms: 1e-4,
        hf_u: 0.1,
    };
    // One of four members saturates: infeasible, graded by the share.
    let outcomes = [cases[0].0, cases[0].0, cases[1].0, cases[0].0];
    let s = score(&outcomes, &norm, 1.0, &LIMITS);
    assert_eq!(
        (s.cost, s.feasible, s.violations),
        (INFEASIBLE * 1.25, false, 1)
    );
    // Its reason is named, with the limit it broke.
    assert_eq!(s.reasons.saturates, 1);
    assert_eq!(s.reasons.slow_convergence + s.reasons.rejected, 0);
    let why = s.reasons.describe(&LIMITS);
    assert!(why.starts_with("1 member(s): torque at its limit"), "{why}");
    assert!(why.contains("sat_frac_max"), "{why}");
    let s = score(&[cases[0].0, Outcome::Rejected], &norm, 1.0, &LIMITS);
    assert_eq!(
        (s.cost, s.feasible, s.dev_rms),
        (2.0 * INFEASIBLE, false, None)
    );
    assert!(
        s.reasons
            .describe(&LIMITS)
            .contains("rejected by a core builder")
    );
    // A feasible cost never exceeds an infeasible one.
    let huge = [ran(1.0, 1e3)];
    assert_eq!(score(&huge, &norm, 1.0, &LIMITS).cost, INFEASIBLE);
}

#[test]
fn nelder_mead_finds_a_minimum_within_its_budget_and_repeats_bit_for_bit() {
    let f = |x: &[f64]| (x[0] - 1.5).powi(2) + 3.0 * (x[1] + 0.5).powi(2);
    let settings = Settings {
        evaluations: 120,
        step: 0.7,
        tolerance: 0.0,
    };
    let h = minimise(&[0.0, 0.0], &settings, &f).unwrap();
    // The budget is met to within one shrink (n = 2 evaluations).
    assert!((120..=122).contains(&h.len()), "{}", h.len());
    let b = &h[best(&h).unwrap()];
    assert!(
        (b.0[0] - 1.5).abs() < 1e-3 && (b.0[1] + 0.5).abs() < 1e-3,
        "{b:?}"
    );
    let again = minimise(&[0.0, 0.0], &settings, &f).unwrap();
    let bits = |h: &super::optimise::History| -> Vec<u64> {
        h.iter()
            .flat_map(|(x, c)| x.iter().chain([c]).map(|v| v.to_bits()).collect::<Vec<_>>())
            .collect()
    };
    assert_eq!(bits(&h), bits(&again));
    // NaN costs are the worst, not a panic.
    let nan = minimise(
        &[0.0],
        &Settings {
            evaluations: 10,
            ..settings
        },
        &|_| f64::NAN,
    )
    .unwrap();
    assert!(nan.iter().all(|(_, c)| *c == f64::MAX));
    assert!(minimise(&[], &settings, &f).is_err());
}

/// A small ensemble: 2 tuning members, 1 held out, 6 s runs, on the
/// reference circle and a lemniscate.
fn small() -> String {
    let tune =
        "noise_std_dev = [0.005, 0.005]\nevaluations = 10\nweights = [1.0]\nsat_frac_max = 1e-3\n";
    super::fixtures::small_ensemble(2, 1, tune)
}

#[test]
fn the_ensemble_evaluates_members_by_index_and_rejects_bad_gains() {
    let s = Scenario::from_toml_str(&small()).unwrap();
    let e = Ensemble::new(&s, s.tune.as_ref().unwrap()).unwrap();
    assert_eq!((e.tuning_set(), e.held_out_set()), (0..2, 2..3));
    let law = e.scenario_law(Controller::SmcNdo);
    let one = e.evaluate(2, Controller::SmcNdo, &law).unwrap();
    let all = e.evaluate_set(0..3, Controller::SmcNdo, &law).unwrap();
    assert_eq!(all[2], one);
    assert_ne!(all[0], all[1], "members differ");
    let bad = match law {
        LawConfig::Ndo {
            mut gains,
            fixed_point,
        } => {
            gains.smc.boundary_layer = 0.0;
            LawConfig::Ndo { gains, fixed_point }
        }
        other => other,
    };
    assert_eq!(
        e.evaluate(0, Controller::SmcNdo, &bad).unwrap(),
        Outcome::Rejected
    );
    assert!(
        e.rejection(Controller::SmcNdo, &bad)
            .unwrap()
            .path
            .contains("boundary_layer")
    );
    assert!(e.evaluate(3, Controller::SmcNdo, &law).is_err());
}

#[test]
fn an_evaluation_scores_the_bits_of_a_plain_full_run() {
    let s = Scenario::from_toml_str(&small()).unwrap();
    let e = Ensemble::new(&s, s.tune.as_ref().unwrap()).unwrap();
    let law = e.scenario_law(Controller::SmcNdo);
    // The member as a plain run: the path evaluated every period, the speed noise drawn,
    // every trace column recorded.
    let member = e.member(1).unwrap();
    let mut plain = member.setup.clone();
    let path = &s.tune.as_ref().unwrap().paths[member.draw.path];
    plain.reference = Trajectory::new(path, None).unwrap();
    plain.speed_noise = None;
    let factory = LawFactory::new(
        &law,
        &member.model,
        &s.outer_loop,
        e.estimator().as_ref(),
        s.run.period_s as f32,
    )
    .unwrap();
    let trace = simulate(&plain, factory.instantiate().as_mut(), true).unwrap();
    assert!(trace.has_all_columns());
    let want = Metrics::compute(&trace, &e.metrics).unwrap();
    // Twice: the second run records into the first one's (metrics-only) trace.
    for _ in 0..2 {
        match e.evaluate(1, Controller::SmcNdo, &law).unwrap() {
            Outcome::Ran(got) => assert_eq!(format!("{got:?}"), format!("{want:?}")),
            Outcome::Rejected => panic!("the scenario's gains build"),
        }
    }
}

#[test]
fn the_memo_runs_each_set_and_law_once_and_gives_back_its_outcomes() {
    let s = Scenario::from_toml_str(&small()).unwrap();
    let e = Ensemble::new(&s, s.tune.as_ref().unwrap()).unwrap();
    let memo = Memo::default();
    let law = e.scenario_law(Controller::SmcNdo);
    let mut other = law;
    if let LawConfig::Ndo { gains, .. } = &mut other {
        gains.smc.lambda *= 2.0;
    }
    let direct = e.evaluate_set(0..2, Controller::SmcNdo, &law).unwrap();
    let run = |set, law| memo.evaluate_set_with(&e, set, Controller::SmcNdo, law, None);
    assert_eq!(run(0..2, &law).unwrap(), direct);
    assert_eq!(run(0..2, &law).unwrap(), direct, "read back");
    assert_eq!(memo.len(), 1);
    assert_ne!(run(0..2, &other).unwrap(), direct, "other gains run");
    assert_eq!(run(1..2, &law).unwrap(), direct[1..], "another set runs");
    assert_eq!(memo.len(), 3);
}

#[test]
fn a_small_tuning_lowers_the_cost_repeats_and_writes_readable_gains() {
    let dir = scratch_dir("tune-e2e");
    let file = dir.join("small.toml");
    std::fs::write(&file, small()).unwrap();
    let request = |out: &str| super::fixtures::tune_request(&file, &dir.join(out));
    let a = tune(&request("a")).unwrap();
    let w = &a.record.weights[0];
    assert!(w.evaluations >= 10 && w.history.len() == w.evaluations);
    assert!(
        w.tuned.tuning.cost < a.record.scenario_gains.tuning.cost,
        "tuned {} vs scenario {}",
        w.tuned.tuning.cost,
        a.record.scenario_gains.tuning.cost
    );
    // The reported cost is the best of the history, and it is what the tuned gains score.
    let best_cost = w.history[w.best_evaluation].cost;
    assert_eq!(best_cost, w.tuned.tuning.cost);
    let b = tune(&request("b")).unwrap();
    assert_eq!(a.record, b.record, "same seed, same result");
    let json_a = std::fs::read(dir.join("a/tune.json")).unwrap();
    assert_eq!(json_a, std::fs::read(dir.join("b/tune.json")).unwrap());
    let gains = std::fs::read_to_string(dir.join("a/gains.toml")).unwrap();
    let s = Scenario::from_toml_str(&gains).unwrap();
    Plan::new(&s, &[], &[Controller::SmcNdo]).unwrap();
    let LawConfig::Ndo { gains: g, .. } = s.law_config(Controller::SmcNdo) else {
        panic!("not smc_ndo");
    };
    assert_eq!(f64::from(g.smc.lambda), w.tuned.gains["lambda"]);
    let svg = std::fs::read_to_string(dir.join("a/pareto.svg")).unwrap();
    assert!(svg.contains("hf_u") && svg.contains("dev_rms"));
    assert!(a.summary.contains("held-out"));
}
