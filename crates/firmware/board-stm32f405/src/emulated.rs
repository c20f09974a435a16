//! Stand-ins for what QEMU's `netduinoplus2` does not model (feature `emulation`):
//! the encoders and bridges (a simulated pair of wheels fed by the duty the drive
//! writes) and the parameter store's flash (RAM). The clock, the link, the service
//! and the tick are the shipped ones. What each stand-in leaves untested:
//! `docs/emulation.md`.

use ndo_smc_app::link::{RECORD_MAX, RamFlash};
use ndo_smc_app::{DriveOutput, Hardware, Wheels};
use stm32f4xx_hal::pac::TIM5;

/// The parameter store's stand-in: two RAM slots, blank at every start.
pub type StoreFlash = RamFlash<RECORD_MAX>;

/// Wheel-space inertia M⁻¹ [1/(kg m²)] of the default robot (the paper's, 15 kg): M =
/// Tᵀ·diag(m, I)·T + I_w·I₂ with T = [[r/2, r/2], [r/b, −r/b]] gives M = [[0.286875,
/// −0.260625], [−0.260625, 0.286875]] kg m², the coupled inertia the controller's model has.
const INERTIA_INV: [[f32; 2]; 2] = [[19.960_861, 18.134_377], [18.134_377, 19.960_861]];
/// Viscous friction [N m s/rad].
const B: f32 = 0.005;
/// Wheel torque per volt and back-EMF damping at the wheel: the default motor
/// (`ndo-smc-app`): 1 N m/V, 1 N m s/rad, 24 V supply.
const SUPPLY_V: f32 = 24.0;
/// The default encoder's counts per wheel revolution (`encoder.counts_per_rev`).
const DEFAULT_COUNTS_PER_REV: u32 = 163_840;

/// Two wheels of the default robot M·ẇ = τ − b·w, τ = V_s·duty − w, integrated over one
/// control period at
/// every `write_outputs`, read through encoder counts
/// as the QEI would count them (left encoder and motor mounted mirrored, as the
/// default parameters say), at the resolution `encoder.counts_per_rev` says (as if the
/// encoder fitted were the one configured; [`Emulated::fit_encoder`]).
pub struct Emulated {
    /// TIM5 counting microseconds.
    pub clock: TIM5,
    w: [f32; 2],
    angle: [f32; 2],
    duty: [f32; 2],
    period_s: f32,
    counts_per_rev: u32,
    counts_per_rad: f32,
    /// Added to each counter so that a change of resolution does not move it \[counts\].
    offset: [i32; 2],
}

impl Emulated {
    /// At rest; the wheels advance `period_s` \[s\] per control period.
    pub fn new(clock: TIM5, period_s: f32) -> Self {
        Self {
            clock,
            w: [0.0; 2],
            angle: [0.0; 2],
            duty: [0.0; 2],
            period_s,
            counts_per_rev: DEFAULT_COUNTS_PER_REV,
            counts_per_rad: per_rad(DEFAULT_COUNTS_PER_REV),
            offset: [0; 2],
        }
    }

    /// Fits an encoder of `counts_per_rev` counts per wheel revolution; the counters
    /// keep their readings (a resolution set at run time is not a jump of the wheel).
    pub fn fit_encoder(&mut self, counts_per_rev: u32) {
        if counts_per_rev == self.counts_per_rev || counts_per_rev == 0 {
            return;
        }
        let before = self.raw();
        self.counts_per_rev = counts_per_rev;
        self.counts_per_rad = per_rad(counts_per_rev);
        let after = self.raw();
        self.offset = [0, 1].map(|i| {
            let (b, a) = (before.get(i).copied(), after.get(i).copied());
            let o = self.offset.get(i).copied().unwrap_or(0);
            o.wrapping_add(b.unwrap_or(0).wrapping_sub(a.unwrap_or(0)))
        });
    }

    /// The counts of the wheel angles at the current resolution, without the offset
    /// (the left mirrored).
    fn raw(&self) -> [i32; 2] {
        #[allow(clippy::cast_possible_truncation)] // wraps like the 16-bit counter below
        let count = |a: f32| (a * self.counts_per_rad) as i32;
        [count(self.angle[0]), count(-self.angle[1])]
    }

    fn advance(&mut self, dt: f32) {
        // Four Euler substeps: at 1 kHz, dt/4 = 250 µs ≪ the fastest time constant, the
        // common mode's (M·[1, 1] = 0.026 kg m² against 1 + b N m s/rad: 26 ms).
        let h = dt / 4.0;
        for _ in 0..4 {
            let net = [0, 1].map(|i| {
                let (d, w) = (self.duty.get(i).copied(), self.w.get(i).copied());
                let (d, w) = (d.unwrap_or(0.0), w.unwrap_or(0.0));
                SUPPLY_V * d - w - B * w
            });
            let [[a, b], [c, d]] = INERTIA_INV;
            let acc = [a * net[0] + b * net[1], c * net[0] + d * net[1]];
            for ((w, angle), acc) in self.w.iter_mut().zip(self.angle.iter_mut()).zip(acc) {
                *w += acc * h;
                *angle += *w * h;
            }
        }
    }
}

impl Hardware for Emulated {
    fn read_encoders(&mut self) -> Wheels<u16> {
        let [r, l] = self.raw();
        let [or, ol] = self.offset;
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)] // wrapping 16-bit
        let counter = |c: i32, o: i32| c.wrapping_add(o) as u16;
        Wheels::new(counter(r, or), counter(l, ol))
    }

    fn write_outputs(&mut self, output: DriveOutput) {
        // One nominal period per tick, not the measured time since the last one: the
        // drive turns counts into speeds over the nominal period, and QEMU's timing
        // jitters with the host's load (a 10 ms stall would read as 10× the speed).
        self.advance(self.period_s);
        self.duty = match output {
            // Bridge coordinates → wheel coordinates (left motor mirrored).
            DriveOutput::Run(d) => [d.right, -d.left],
            // Braking shorts the motor: zero volts, the back-EMF damps.
            DriveOutput::Brake => [0.0; 2],
            // Coasting: no current, i.e. the bridge voltage equals the back-EMF.
            DriveOutput::Coast => [self.w[0] / SUPPLY_V, self.w[1] / SUPPLY_V],
        };
    }

    fn now_us(&mut self) -> u32 {
        self.clock.cnt().read().bits()
    }
}

/// Counts per wheel radian of an encoder of `counts_per_rev` counts per revolution.
fn per_rad(counts_per_rev: u32) -> f32 {
    #[allow(clippy::cast_precision_loss)] // a resolution, rounded to f32
    let counts = counts_per_rev as f32;
    counts / core::f32::consts::TAU
}
