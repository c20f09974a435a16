//! The composed controller: identical to running the two loops by hand, for every law and
//! scalar; the state is created from the first measured speeds; faults of either loop show.

mod common;

use common::*;
use ndo_smc::{
    Cascade, I16F16, InputFault, KanayamaGains, OuterLoop, PiConfig, PiGains, Pose, ReferenceState,
    Scalar, VelocityController, VelocityInput, Wheels,
};
use proptest::prelude::*;

fn outer() -> OuterLoop {
    OuterLoop::new(&model(), &KanayamaGains::paper()).unwrap()
}

fn pi<S: Scalar>() -> PiConfig<S> {
    let gains = PiGains::tuned_on_mode(&model(), ndo_smc::InertiaMode::Yaw, 25.0);
    PiConfig::new(&model(), &gains, TS).unwrap()
}

/// One period's inputs: reference, pose, measured speeds.
type Inputs = (ReferenceState, Pose, Wheels<f32>);

fn inputs() -> impl Strategy<Value = Vec<Inputs>> {
    let one = (
        -3.0f32..3.0,
        -3.0f32..3.0,
        -3.0f32..3.0,
        0.0f32..1.0,
        -1.0f32..1.0,
        -20.0f32..20.0,
        -20.0f32..20.0,
    )
        .prop_map(|(x, y, th, v, om, wr, wl)| {
            let reference = ReferenceState {
                pose: Pose {
                    x: x + 0.01,
                    y: y - 0.02,
                    theta: th + 0.05,
                },
                v,
                omega: om,
                v_dot: 0.0,
                omega_dot: 0.0,
            };
            (reference, Pose { x, y, theta: th }, Wheels::new(wr, wl))
        });
    prop::collection::vec(one, 1..40)
}

/// The loops by hand, as every caller wrote them before the cascade existed.
fn by_hand<S: Scalar, C: VelocityController<S>>(c: &C, steps: &[Inputs]) -> Vec<[u32; 8]> {
    let o = outer();
    let mut state: Option<C::State> = None;
    let mut out = Vec::new();
    for (r, p, w) in steps {
        let (wr, outer_fault) = o.step_flagged(r, p, *w);
        let input = VelocityInput {
            w: w.map(S::from_f32),
            w_ref: wr.w_ref.map(S::from_f32),
            w_ref_dot: wr.w_ref_dot.map(S::from_f32),
        };
        let st = state.get_or_insert_with(|| c.new_state(input.w));
        let rec = c.step(st, &input);
        let fault = outer_fault | c.fault(st);
        out.push(bits(
            wr.w_ref,
            rec.torque.map(S::to_f32),
            rec.d_hat.map(S::to_f32),
            fault,
        ));
    }
    out
}

fn bits(w_ref: Wheels<f32>, torque: Wheels<f32>, d_hat: Wheels<f32>, f: InputFault) -> [u32; 8] {
    [
        w_ref.right.to_bits(),
        w_ref.left.to_bits(),
        torque.right.to_bits(),
        torque.left.to_bits(),
        d_hat.right.to_bits(),
        d_hat.left.to_bits(),
        u32::from(f.is_empty()),
        u32::from(f == InputFault::NONE),
    ]
}

fn cascaded<S: Scalar, C: VelocityController<S>>(c: C, steps: &[Inputs]) -> Vec<[u32; 8]> {
    let mut cascade = Cascade::<S, C>::new(outer(), c);
    steps
        .iter()
        .map(|(r, p, w)| {
            let s = cascade.step(r, p, *w);
            bits(
                s.wheel_ref.w_ref,
                s.record.torque.map(S::to_f32),
                s.record.d_hat.map(S::to_f32),
                s.fault,
            )
        })
        .collect()
}

proptest! {
    #[test]
    fn equals_the_loops_by_hand(steps in inputs()) {
        prop_assert_eq!(cascaded(smc_ndo::<f32>(), &steps), by_hand(&smc_ndo::<f32>(), &steps));
        prop_assert_eq!(
            cascaded(smc_ndo::<I16F16>(), &steps),
            by_hand(&smc_ndo::<I16F16>(), &steps)
        );
        prop_assert_eq!(cascaded(smc::<f32>(), &steps), by_hand(&smc::<f32>(), &steps));
        prop_assert_eq!(cascaded(pi::<f32>(), &steps), by_hand(&pi::<f32>(), &steps));
    }
}

#[test]
fn state_starts_from_the_first_measured_speeds() {
    let mut c = Cascade::<f32, _>::new(outer(), smc_ndo::<f32>());
    assert!(c.state().is_none());
    let w0 = Wheels::new(3.0, -2.0);
    c.prime(w0);
    let primed = *c.state().unwrap();
    assert_eq!(primed, smc_ndo::<f32>().new_state(w0));
    // A second prime keeps the state it has.
    c.prime(Wheels::new(9.0, 9.0));
    assert_eq!(*c.state().unwrap(), primed);
}

#[test]
fn a_rejected_pose_shows_in_the_fault_and_stops_the_outer_loop() {
    let mut c = Cascade::<f32, _>::new(outer(), smc_ndo::<f32>());
    let r = ReferenceState {
        pose: Pose {
            x: 1.0,
            y: 0.0,
            theta: 0.0,
        },
        v: 0.5,
        omega: 0.0,
        v_dot: 0.0,
        omega_dot: 0.0,
    };
    let bad = Pose {
        x: f32::NAN,
        y: 0.0,
        theta: 0.0,
    };
    let s = c.step(&r, &bad, Wheels::splat(0.0));
    assert!(!s.fault.is_empty());
    assert_eq!(s.wheel_ref.w_ref, Wheels::splat(0.0));
    let good = c.step(&r, &Pose::default(), Wheels::splat(0.0));
    assert!(good.fault.is_empty(), "{:?}", good.fault);
}
