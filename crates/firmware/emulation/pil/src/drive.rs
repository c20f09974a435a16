//! The board firmware's application (`ndo-smc-app`: encoders → safety → SMC-NDO →
//! motor map → bridges) on a simulated drive, for the watchdog, flood and period modes.
//!
//! The simulation replaces only what the board's `Hardware` impl touches (two 16-bit
//! encoder counters, the bridges, a microsecond clock); `AppConfig::tick` is the
//! board's, built from the same `AppParams::default()` (paper robot and gains, 1 kHz).

use ndo_smc_app::{AppParams, DriveOutput, Hardware, Wheels};

/// Wheel speed the default motor reaches at full duty with no load: V_s/(k_e·N) =
/// 24 V/(0.05 V s/rad · 20) \[rad/s\].
const FULL_DUTY_SPEED: f32 = 24.0;
/// Time constant of the simulated wheels' first-order speed response \[s\].
const TIME_CONSTANT_S: f32 = 0.05;
/// One turn of a 16-bit counter \[counts\].
const COUNTER_TURN: f32 = 65_536.0;

/// Two wheels with a first-order speed response to the duty, their encoders and a
/// clock that advances one control period per tick.
pub struct SimDrive {
    w: Wheels<f32>,
    position: Wheels<f32>,
    now_us: u32,
    period_us: u32,
    period_s: f32,
    counts_per_rad: f32,
    encoder_sign: Wheels<f32>,
    motor_sign: Wheels<f32>,
    output: DriveOutput,
}

impl SimDrive {
    /// Wheels at rest, counters at zero, the clock at zero.
    pub fn new(params: &AppParams) -> Self {
        let sign = |invert: bool| if invert { -1.0 } else { 1.0 };
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)] // 1000 µs, rounded
        let period_us = (params.period_s * 1.0e6 + 0.5) as u32;
        #[allow(clippy::cast_precision_loss)] // 163 840 is exact in f32
        let counts = params.encoder.counts_per_rev as f32;
        Self {
            w: Wheels::splat(0.0),
            position: Wheels::splat(0.0),
            now_us: 0,
            period_us,
            period_s: params.period_s,
            counts_per_rad: counts / core::f32::consts::TAU,
            encoder_sign: Wheels::from(params.encoder.invert).map(sign),
            motor_sign: Wheels::from(params.motor.invert).map(sign),
            output: DriveOutput::Brake,
        }
    }

    /// Moves the wheels through one control period under the last output.
    pub fn advance(&mut self) {
        let duty = match self.output {
            DriveOutput::Run(d) => d.zip_with(self.motor_sign, |d, s| d * s),
            DriveOutput::Brake | DriveOutput::Coast => Wheels::splat(0.0),
        };
        let k = self.period_s / TIME_CONSTANT_S;
        self.w = self
            .w
            .zip_with(duty, |w, d| w + (FULL_DUTY_SPEED * d - w) * k);
        let step = self.w.zip_with(self.encoder_sign, |w, s| {
            w * s * self.counts_per_rad * self.period_s
        });
        self.position = self.position.zip_with(step, |p, dp| {
            let q = p + dp;
            if q >= COUNTER_TURN {
                q - COUNTER_TURN
            } else if q < 0.0 {
                q + COUNTER_TURN
            } else {
                q
            }
        });
        self.now_us = self.now_us.wrapping_add(self.period_us);
    }

    /// The simulated wheel speeds \[rad/s\].
    pub fn speed(&self) -> Wheels<f32> {
        self.w
    }
}

impl Hardware for SimDrive {
    fn read_encoders(&mut self) -> Wheels<u16> {
        // In [0, 65536): the saturating cast truncates to the count.
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        self.position.map(|p| p as u16)
    }

    fn write_outputs(&mut self, output: DriveOutput) {
        self.output = output;
    }

    fn now_us(&mut self) -> u32 {
        self.now_us
    }
}
