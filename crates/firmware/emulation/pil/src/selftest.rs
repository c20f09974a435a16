//! A self test of the real step on the target against values derived by hand; catches
//! a broken FPU set-up or soft-float path before any replay.

use ndo_smc::{KanayamaGains, ObserverGains, PiGains, RobotParams};
use ndo_smc::{SmcGains, VelocityController, Wheels};
use ndo_smc_pil_kernel::{
    Header, Input, Law, Probe, ScalarKind, Unmeasured, VelocityKind, Visit, WireScalar, build,
};

/// One step with the robot exactly on the reference and the wheels at the reference
/// speeds; returns the applied torque.
struct OnReference;

impl Visit for OnReference {
    type Out = Wheels<f32>;
    fn visit<S: WireScalar, C: VelocityController<S>>(self, mut law: Law<S, C>) -> Wheels<f32> {
        let x = Input::on_reference();
        law.step(&x, &mut Unmeasured)
            .record::<S>()
            .torque
            .map(S::to_f32)
    }
}

/// SMC (no observer) on the paper robot: on the reference s ≈ 0, so τ ≈ b_w·w =
/// 0.005·(16.2, 15.8) = (0.081, 0.079) N m, in `f32` and in Q16.16.
pub fn run() -> bool {
    let scalars: &[ScalarKind] = if cfg!(feature = "fixed-point") {
        &[ScalarKind::F32, ScalarKind::I16F16]
    } else {
        &[ScalarKind::F32]
    };
    scalars.iter().all(|&scalar| {
        let header = Header {
            velocity: VelocityKind::Smc,
            scalar,
            probe: Probe::Step,
            robot: RobotParams::paper_figures(),
            outer: KanayamaGains::paper(),
            smc: SmcGains::paper(),
            observer: ObserverGains::paper(),
            pi: PiGains { kp: 0.0, ki: 0.0 },
            period_s: 1.0e-3,
            estimator: None,
        };
        build(&header, OnReference)
            .is_ok_and(|tau| (tau.right - 0.081).abs() < 2e-3 && (tau.left - 0.079).abs() < 2e-3)
    })
}
