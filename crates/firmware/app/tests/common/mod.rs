//! Test doubles: a scripted bench and a simulated two-wheel drive.
//!
//! The simulator is written from the physics, not from the code under test: wheel
//! space inertia M = Tᵀ·diag(m, I)·T + I_w·I₂ (T = [[r/2, r/2], [r/b, −r/b]]),
//! M·ẇ = τ_motor − b_w·w − τ_load, motor τ = g_v·V − b_emf·w, V = duty·V_s, integrated
//! with 20 forward-Euler substeps per control period, encoders counting the shaft angle.

// Tests index, unwrap and panic freely: a panic is a test failure.
#![allow(
    clippy::indexing_slicing,
    clippy::needless_range_loop,
    clippy::panic,
    clippy::unwrap_used,
    dead_code
)]

pub mod link;

use ndo_smc::RobotParams;
use ndo_smc_app::{
    AppConfig, AppParams, AppState, Command, DriveOutput, Hardware, MotorParams, TickRecord, Wheels,
};

/// The control period of the app tests [µs] (1 kHz).
pub const TICK_US: u32 = 1000;

/// Encoders at rest for a period.
pub const STILL: Wheels<i32> = Wheels::new(0, 0);

/// An f32 app built from `params`, its state and a bench at rest.
pub fn setup(params: &AppParams) -> (AppConfig<f32>, AppState<f32>, Bench) {
    let config = AppConfig::<f32>::new(params).unwrap();
    let hw = Bench::new();
    let state = AppState::new(&config, hw.counts, hw.now);
    (config, state, hw)
}

/// One tick, one period after moving the encoders by `d` counts.
pub fn tick(
    config: &AppConfig<f32>,
    state: &mut AppState<f32>,
    hw: &mut Bench,
    d: Wheels<i32>,
    command: Option<Command>,
) -> TickRecord {
    hw.advance(d, TICK_US);
    config.tick(state, hw, command)
}

/// Encoder counts and clock set by the test; the last output is recorded.
pub struct Bench {
    pub counts: Wheels<u16>,
    pub now: u32,
    pub output: Option<DriveOutput>,
    pub writes: u32,
}

impl Bench {
    pub fn new() -> Self {
        Self {
            counts: Wheels::new(0, 0),
            now: 0,
            output: None,
            writes: 0,
        }
    }

    /// Moves the encoders by `d` counts and the clock by `us` µs.
    pub fn advance(&mut self, d: Wheels<i32>, us: u32) {
        self.counts = Wheels::new(
            self.counts.right.wrapping_add(d.right as u16),
            self.counts.left.wrapping_add(d.left as u16),
        );
        self.now = self.now.wrapping_add(us);
    }
}

impl Hardware for Bench {
    fn read_encoders(&mut self) -> Wheels<u16> {
        self.counts
    }
    fn write_outputs(&mut self, output: DriveOutput) {
        self.output = Some(output);
        self.writes += 1;
    }
    fn now_us(&mut self) -> u32 {
        self.now
    }
}

/// M(m, I) for the robot, by the formula (f64, row-major).
pub fn inertia(p: &RobotParams, scale: f64) -> [[f64; 2]; 2] {
    let (m, i) = (f64::from(p.mass) * scale, f64::from(p.yaw_inertia) * scale);
    let a = f64::from(p.wheel_radius) / 2.0;
    let c = f64::from(p.wheel_radius) / f64::from(p.track_width);
    let iw = f64::from(p.wheel_inertia);
    let diag = m * a * a + i * c * c + iw;
    let off = m * a * a - i * c * c;
    [[diag, off], [off, diag]]
}

pub fn inverse(m: [[f64; 2]; 2]) -> [[f64; 2]; 2] {
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    [
        [m[1][1] / det, -m[0][1] / det],
        [-m[1][0] / det, m[0][0] / det],
    ]
}

pub fn mul(m: [[f64; 2]; 2], v: [f64; 2]) -> [f64; 2] {
    [
        m[0][0] * v[0] + m[0][1] * v[1],
        m[1][0] * v[0] + m[1][1] * v[1],
    ]
}

/// Simulated drive: two motors on a differential-drive robot.
pub struct Plant {
    pub w: [f64; 2],
    pub angle: [f64; 2],
    pub load: [f64; 2],
    pub now: u32,
    pub period_us: u32,
    pub output: DriveOutput,
    /// The clock at each wheel's last count change [µs], as a capture latches it.
    pub edge_us: [u32; 2],
    inertia_inv: [[f64; 2]; 2],
    viscous: f64,
    g_v: f64,
    b_emf: f64,
    supply: f64,
    counts_per_rad: f64,
    motor_sign: [f64; 2],
    encoder_sign: [f64; 2],
}

impl Plant {
    /// `mass_scale` multiplies m and I of the plant (1.1: the controller's model is light).
    pub fn new(
        robot: &RobotParams,
        mass_scale: f64,
        motor: &MotorParams,
        counts_per_rev: u32, // per wheel revolution
        period_us: u32,
    ) -> Self {
        let n = f64::from(motor.gear_ratio);
        let g_v = f64::from(motor.gear_efficiency) * n * f64::from(motor.torque_constant)
            / f64::from(motor.resistance);
        let sign = |b: bool| if b { -1.0 } else { 1.0 };
        Self {
            w: [0.0; 2],
            angle: [0.0; 2],
            load: [0.0; 2],
            now: 0,
            period_us,
            output: DriveOutput::Brake,
            edge_us: [0; 2],
            inertia_inv: inverse(inertia(robot, mass_scale)),
            viscous: f64::from(robot.viscous_friction),
            g_v,
            b_emf: g_v * n * f64::from(motor.back_emf_constant),
            supply: f64::from(motor.supply_voltage),
            counts_per_rad: f64::from(counts_per_rev) / core::f64::consts::TAU,
            motor_sign: motor.invert.map(sign),
            // The bench mounts the encoders like the motors.
            encoder_sign: motor.invert.map(sign),
        }
    }

    /// Advances one control period with the output last written.
    pub fn step(&mut self) {
        let duty = match self.output {
            DriveOutput::Run(d) => [
                f64::from(d.right) * self.motor_sign[0],
                f64::from(d.left) * self.motor_sign[1],
            ],
            // Braking shorts the motor: V = 0, only back-EMF damping remains.
            DriveOutput::Brake => [0.0; 2],
            DriveOutput::Coast => [f64::NAN; 2],
        };
        let n = 20;
        let h = f64::from(self.period_us) * 1e-6 / f64::from(n);
        for j in 0..n {
            let before = self.positions();
            let mut tau = [0.0; 2];
            for i in 0..2 {
                let motor = if duty[i].is_nan() {
                    0.0
                } else {
                    self.g_v * duty[i] * self.supply - self.b_emf * self.w[i]
                };
                tau[i] = motor - self.viscous * self.w[i] - self.load[i];
            }
            let acc = mul(self.inertia_inv, tau);
            for i in 0..2 {
                self.angle[i] += h * self.w[i];
                self.w[i] += h * acc[i];
            }
            let after = self.positions();
            for i in 0..2 {
                let (x0, x1) = (before[i], after[i]);
                if x0.floor() != x1.floor() {
                    // The last boundary crossed: ⌊x1⌋ going up, ⌈x1⌉ going down.
                    let edge = if x1 > x0 { x1.floor() } else { x1.ceil() };
                    let at = (f64::from(j) + (edge - x0) / (x1 - x0)) * h * 1e6;
                    self.edge_us[i] = self.now.wrapping_add(at as u32);
                }
            }
        }
        self.now = self.now.wrapping_add(self.period_us);
    }

    /// The wheel angles in counts as the encoders see them [counts].
    fn positions(&self) -> [f64; 2] {
        [0, 1].map(|i| self.angle[i] * self.counts_per_rad * self.encoder_sign[i])
    }

    /// True lumped disturbance in the controller's acceleration coordinates for a
    /// controller whose model is `model_inv` = M_n⁻¹ and whose plant matches it:
    /// d = −M_n⁻¹·τ_load [rad/s²].
    pub fn load_disturbance(&self, model_inv: [[f64; 2]; 2]) -> [f64; 2] {
        let d = mul(model_inv, self.load);
        [-d[0], -d[1]]
    }
}

impl Hardware for Plant {
    fn read_encoders(&mut self) -> Wheels<u16> {
        let count = |i: usize| {
            let c = (self.angle[i] * self.counts_per_rad * self.encoder_sign[i]).floor() as i64;
            c as u16 // wraps like the 16-bit timer
        };
        Wheels::new(count(0), count(1))
    }
    fn write_outputs(&mut self, output: DriveOutput) {
        self.output = output;
    }
    fn now_us(&mut self) -> u32 {
        self.now
    }
    fn read_edge_times(&mut self) -> Option<Wheels<u32>> {
        Some(Wheels::new(self.edge_us[0], self.edge_us[1]))
    }
}
