//! The firmware's trace-replay input: recorded controller inputs fed back to a fresh
//! host controller reproduce the recorded outputs bit for bit, through the file format.

use ndo_smc_sil::controller::Controller;
use ndo_smc_sil::report::replay::{self, RECORD_BYTES};
use ndo_smc_tests::reference_plan;

#[test]
fn recorded_inputs_replay_to_the_recorded_outputs() {
    let p = &reference_plan().presets[0];
    for (c, f) in &p.laws {
        if !matches!(
            c,
            Controller::SmcNdo | Controller::SmcNdoFixed | Controller::Pid
        ) {
            continue;
        }
        let (trace, records) =
            replay::record_controller_inputs(&p.setup, f.instantiate().as_mut(), c.has_observer())
                .expect("valid setup");
        assert_eq!(records.len(), 40_000);
        let bytes = replay::encode(&records);
        assert_eq!(bytes.len(), 40_000 * RECORD_BYTES);
        let decoded = replay::decode(&bytes).expect("whole records");
        assert_eq!(
            replay::replay_mismatch(f.instantiate().as_mut(), &decoded),
            None,
            "{c}"
        );
        // The recorded torques are the ones the plant got.
        for (k, r) in decoded.iter().enumerate().step_by(997) {
            assert_eq!(
                f64::from(r.output.record.torque.right),
                trace.torque[k][0],
                "{c} k={k}"
            );
        }
        // A corrupted input is noticed.
        let mut bad = decoded.clone();
        bad[123].input.w.left += 0.5;
        assert!(
            replay::replay_mismatch(f.instantiate().as_mut(), &bad).is_some(),
            "{c}"
        );
    }
}
