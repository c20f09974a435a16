//! Sequences of Kanayama outer-loop steps on arbitrary gains, limits and inputs. Checks:
//! every output is finite; a rejected input gives exactly the stop command and the flag
//! `check` reports; an accepted one gives no flag.
#![no_main]

use libfuzzer_sys::fuzz_target;
use ndo_smc::{NominalModel, OuterLoop, Pose, ReferenceState, WheelReference};
use ndo_smc_fuzz::{Bytes, kanayama_gains, pose_limits, robot_params};

fuzz_target!(|data: &[u8]| {
    let mut b = Bytes::new(data);
    let head = b.u8();
    let Ok(model) = NominalModel::new(&robot_params(&mut b)) else {
        return;
    };
    let Ok(mut outer) = OuterLoop::new(&model, &kanayama_gains(&mut b)) else {
        return;
    };
    if head & 1 != 0 {
        let Ok(o) = outer.with_limits(&pose_limits(&mut b)) else {
            return;
        };
        outer = o;
    }
    for _ in 0..1024 {
        if b.is_empty() {
            break;
        }
        let reference = ReferenceState {
            pose: Pose {
                x: b.signal(20.0),
                y: b.signal(20.0),
                theta: b.signal(2000.0),
            },
            v: b.signal(2.0),
            omega: b.signal(2.0),
            v_dot: 0.0,
            omega_dot: 0.0,
        };
        let pose = Pose {
            x: b.signal(20.0),
            y: b.signal(20.0),
            theta: b.signal(2000.0),
        };
        let w = b.wheels(40.0);
        let (out, fault) = outer.step_flagged(&reference, &pose, w);
        assert_eq!(fault, outer.check(&reference, &pose, w));
        assert_eq!(outer.step(&reference, &pose, w), out);
        if !fault.is_empty() {
            assert_eq!(out, WheelReference::default());
        }
        let all = [
            out.w_ref.right,
            out.w_ref.left,
            out.w_ref_dot.right,
            out.w_ref_dot.left,
            out.error.x,
            out.error.y,
            out.error.theta,
            out.v_d,
            out.omega_d,
        ];
        assert!(
            all.iter().all(|x| x.is_finite()),
            "{out:?} from {reference:?} {pose:?} {w:?}"
        );
    }
});
