//! The SIL scenario parser on arbitrary text: `Scenario::from_toml_str` must return a
//! validated scenario or an error naming a field path and a line inside the text (never
//! panic); a validated scenario must plan, and every one of its preset × controller
//! runs, cut to a few periods, must stay finite with torques inside the robot's limit.
#![no_main]

use libfuzzer_sys::fuzz_target;
use ndo_smc_sil::plan::Plan;
use ndo_smc_sil::scenario::Scenario;

/// Periods each accepted scenario's runs are cut to (the full runs take seconds).
const PERIODS: f64 = 48.0;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let mut scenario = match Scenario::from_toml_str(text) {
        Ok(s) => s,
        Err(e) => {
            assert!(!e.message.is_empty(), "an error without a message: {e:?}");
            if let Some(line) = e.line {
                // Line n + 1 after n newlines: an error at the very end of the text.
                assert!(
                    (1..=text.matches('\n').count() + 1).contains(&line),
                    "error line {line} outside the text: {e}"
                );
            }
            let _ = e.to_string();
            return;
        }
    };
    scenario.run.duration_s = scenario.run.period_s * PERIODS;
    let plan = Plan::new(&scenario, &[], &[]).expect("a validated scenario plans");
    for job in plan.jobs() {
        let trace = plan
            .run_job(job)
            .expect("a validated scenario's run starts");
        let limit = plan.presets[job.0].setup.plant.robot.torque_limit;
        let pairs = [
            &trace.w,
            &trace.w_ref,
            &trace.torque,
            &trace.s,
            &trace.d_hat,
        ];
        let columns = [&trace.x, &trace.y, &trace.theta, &trace.deviation];
        assert!(
            pairs
                .iter()
                .all(|c| c.iter().flatten().all(|x| x.is_finite()))
                && columns.iter().all(|c| c.iter().all(|x| x.is_finite())),
            "non-finite value in job {job:?}"
        );
        assert!(
            trace.torque.iter().flatten().all(|t| t.abs() <= limit),
            "torque beyond ±{limit} N m in job {job:?}"
        );
    }
});
