//! Each claim on metrics built to sit just inside and just outside its bound.

use super::*;

fn base() -> Metrics {
    crate::test_util::zero_metrics()
}

/// A preset on which every claim holds, with margins small enough to flip one at a time.
fn passing() -> ControllerMetrics {
    let mut m = ControllerMetrics::new();
    m.insert(
        Controller::Pid,
        Metrics {
            dev_rms: 2e-3,
            ..base()
        },
    );
    m.insert(
        Controller::PidFwd,
        Metrics {
            dev_rms: 0.12,
            sat_frac: 0.3, // not part of the saturation claim
            ..base()
        },
    );
    m.insert(
        Controller::Smc,
        Metrics {
            dev_rms: 0.9e-3,
            dev_max: 6e-3,
            hf_u: 0.2,
            t_conv: Some(8.5),
            ..base()
        },
    );
    m.insert(
        Controller::SmcNdo,
        Metrics {
            dev_rms: 0.012e-3,
            dev_max: 0.05e-3,
            hf_u: 0.1,
            t_conv: Some(0.4),
            ndo_rms: Some(1.0),
            d_rms: 20.0,
            d_peak: 52.0,
            ..base()
        },
    );
    m
}

fn by_id<'a>(claims: &'a [Finding], id: &str) -> &'a Finding {
    claims.iter().find(|c| c.id == id).unwrap()
}

fn verdict_after(id: &str, edit: impl FnOnce(&mut ControllerMetrics)) -> Verdict {
    let mut m = passing();
    edit(&mut m);
    by_id(&evaluate("p", &m), id).verdict
}

fn get(m: &mut ControllerMetrics, c: Controller) -> &mut Metrics {
    m.get_mut(&c).unwrap()
}

#[test]
fn all_hold_on_the_passing_preset_with_numbers() {
    let claims = evaluate("p", &passing());
    assert_eq!(claims.len(), 10);
    for c in &claims {
        assert_eq!(c.verdict, Verdict::Holds, "{}: {}", c.id, c.detail);
    }
    assert!(
        claims
            .iter()
            .all(|c| c.preset.as_deref() == Some("p") && c.enforced)
    );
    assert_eq!(
        by_id(&claims, "smc_ndo_dev_rms_tenth_of_smc").detail,
        "SMC-NDO dev_rms 0.0120 mm < SMC dev_rms/10 = 0.0900 mm"
    );
    assert_eq!(
        by_id(&claims, "pid_fwd_steady_deviation_order_0_1m").detail,
        "pid_fwd dev_rms 0.120 m in [0.03, 0.3] m"
    );
}

#[test]
fn each_claim_fails_just_past_its_bound() {
    use Controller::*;
    let fails = |id, edit: &dyn Fn(&mut ControllerMetrics)| {
        assert_eq!(verdict_after(id, edit), Verdict::Fails, "{id}");
    };
    fails("smc_ndo_dev_rms_tenth_of_smc", &|m| {
        get(m, SmcNdo).dev_rms = 0.09e-3
    });
    fails("smc_ndo_dev_max_below_1mm", &|m| {
        get(m, SmcNdo).dev_max = 1e-3
    });
    fails("smc_dev_max_below_20mm", &|m| get(m, Smc).dev_max = 20e-3);
    fails("smc_ndo_t_conv_below_1s", &|m| {
        get(m, SmcNdo).t_conv = Some(1.0)
    });
    fails("smc_ndo_t_conv_below_1s", &|m| get(m, SmcNdo).t_conv = None);
    fails("smc_t_conv_above_3s", &|m| get(m, Smc).t_conv = Some(3.0));
    fails("ndo_rms_below_fifth_of_d_rms", &|m| {
        get(m, SmcNdo).ndo_rms = Some(4.0)
    });
    fails("ndo_rms_below_fifth_of_d_rms", &|m| {
        get(m, SmcNdo).ndo_rms = None
    });
    fails("d_peak_between_40_and_70", &|m| {
        get(m, SmcNdo).d_peak = 39.9
    });
    fails("d_peak_between_40_and_70", &|m| {
        get(m, SmcNdo).d_peak = 70.1
    });
    fails("smc_ndo_hf_u_below_smc", &|m| get(m, SmcNdo).hf_u = 0.2);
    fails("no_saturation_after_transient", &|m| {
        get(m, Pid).sat_frac = 1e-5
    });
    fails("no_saturation_after_transient", &|m| {
        get(m, SmcNdo).sat_frac = 1e-5
    });
    fails("pid_fwd_steady_deviation_order_0_1m", &|m| {
        get(m, PidFwd).dev_rms = 0.029
    });
    fails("pid_fwd_steady_deviation_order_0_1m", &|m| {
        get(m, PidFwd).dev_rms = 0.31
    });
    fails("smc_dev_max_below_20mm", &|m| {
        get(m, Smc).dev_max = f64::NAN
    });
}

#[test]
fn smc_that_never_converges_satisfies_t_conv_above_3s() {
    let v = verdict_after("smc_t_conv_above_3s", |m| {
        get(m, Controller::Smc).t_conv = None
    });
    assert_eq!(v, Verdict::Holds);
}

#[test]
fn failure_evidence_shows_the_reversed_comparison() {
    let mut m = passing();
    get(&mut m, Controller::SmcNdo).dev_max = 1.3e-3;
    let c = evaluate("p", &m);
    assert_eq!(
        by_id(&c, "smc_ndo_dev_max_below_1mm").detail,
        "SMC-NDO dev_max 1.30 mm ≥ 1 mm"
    );
    assert_eq!(c.iter().filter(|c| c.verdict == Verdict::Fails).count(), 1);
}

#[test]
fn missing_controllers_are_not_evaluated() {
    let mut m = passing();
    m.remove(&Controller::Smc);
    let c = evaluate("p", &m);
    let smc_claim = by_id(&c, "smc_ndo_hf_u_below_smc");
    assert_eq!(smc_claim.verdict, Verdict::NotEvaluated);
    assert_eq!(smc_claim.detail, "needs smc (not run)");
    assert_eq!(
        by_id(&c, "smc_ndo_dev_max_below_1mm").verdict,
        Verdict::Holds
    );
    assert!(c.iter().all(|c| c.verdict != Verdict::Fails));
}
