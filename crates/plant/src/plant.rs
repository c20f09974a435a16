//! The simulated plant: state, one control period per `step`, and the per-step record.

use crate::config::PlantConfig;
use crate::dynamics::{Drive, Dynamics, Held, State, Symmetric2};
use crate::encoder::{EdgeCapture, PeriodMotion};
use crate::error::{ConfigError, finite, non_negative, positive};
use crate::motor::Motor;
use crate::noise::{NoiseTable, TerrainNoise};
use crate::region_lookup::RegionLookup;
use crate::robot::RobotConfig;
use crate::sensor::Sensor;
use crate::speed_noise::SpeedNoiseTable;
use crate::terrain::TerrainRegion;
use serde::{Deserialize, Serialize};

/// Pose and wheel speeds of the robot.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct RobotState {
    /// Axle-midpoint position x [m].
    pub x: f64,
    /// Axle-midpoint position y [m].
    pub y: f64,
    /// Heading θ, CCW from +x [rad] (not wrapped).
    pub theta: f64,
    /// Wheel speeds [w_R, w_L] [rad/s].
    pub w: [f64; 2],
}

/// What happened during one control period.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StepInfo {
    /// Index of the terrain region the period was simulated in.
    pub region: usize,
    /// True lumped disturbance d = ẇ_true − M_n⁻¹(τ − b_w w) at the period start, in the
    /// controller's (nominal) acceleration coordinates [rad/s²] (spec §5).
    pub disturbance: [f64; 2],
    /// Wheel torque applied at the period start, after limits [N m].
    pub applied_torque: [f64; 2],
    /// Contact resistance F per wheel at the period start [N].
    pub contact_force: [f64; 2],
    /// Index of the period just simulated (0 for the first `step`).
    pub k: usize,
}

/// The terrain of a region index the map gives but the terrain does not define: none.
static OFF_MAP: TerrainRegion = TerrainRegion {
    name: String::new(),
    mu_rr: 0.0,
    c_v: 0.0,
    sigma_f: 0.0,
};

/// A differential-drive robot on terrain, advanced one control period at a time.
///
/// Per period k: `measure()` reads the sensors at the period start, then `step(τ)` picks
/// the terrain region from the actual position, holds torque and terrain over the period
/// (zero-order hold) and integrates with one classical RK4 step.
#[derive(Debug, Clone)]
pub struct Plant {
    state: RobotState,
    /// Wheel angles [φ_R, φ_L] [rad], for the encoders.
    angles: [f64; 2],
    k: usize,
    period: f64,
    substeps: u32,
    dynamics: Dynamics,
    /// The robot as configured, with the mass factors of the last payload change.
    robot: RobotConfig,
    /// Per-wheel scale of μ_rr and c_v (1 = the terrain as configured).
    traction: [f64; 2],
    nominal_inverse: Symmetric2,
    viscous_friction: f64,
    regions: Vec<TerrainRegion>,
    map: RegionLookup,
    noise: NoiseTable,
    noise_tail: TerrainNoise,
    sensor: Sensor,
    /// The motor that torque commands go through, if configured.
    motor: Option<Motor>,
    /// The motor that voltage commands go through (the configured one or the default).
    voltage_motor: Motor,
}

impl Plant {
    /// A plant with control period `period_s` [s] starting at `initial`, with terrain
    /// noise precomputed for `steps` periods from `config.seed`.
    pub fn new(
        config: &PlantConfig,
        period_s: f64,
        steps: usize,
        initial: RobotState,
    ) -> Result<Self, ConfigError> {
        positive("", "period_s", period_s)?;
        let noise = NoiseTable::new(config.seed, period_s, steps);
        Self::with_noise(config, period_s, noise, initial)
    }

    /// Like `new`, but with a noise table shared with other runs (its seed wins over
    /// `config.seed`); the table must have been made for the same period.
    pub fn with_noise(
        config: &PlantConfig,
        period_s: f64,
        noise: NoiseTable,
        initial: RobotState,
    ) -> Result<Self, ConfigError> {
        config.validate()?;
        positive("", "period_s", period_s)?;
        if noise.tail().alpha() != TerrainNoise::new(0, period_s).alpha() {
            return Err(ConfigError::new(
                "noise",
                "table was made for a different control period",
            ));
        }
        finite("initial", "x", initial.x)?;
        finite("initial", "y", initial.y)?;
        finite("initial", "theta", initial.theta)?;
        finite("initial", "w[0]", initial.w[0])?;
        finite("initial", "w[1]", initial.w[1])?;
        let robot = &config.robot;
        let angles = [0.0; 2];
        Ok(Self {
            state: initial,
            angles,
            k: 0,
            period: period_s,
            substeps: 1,
            dynamics: Dynamics::new(robot),
            robot: robot.clone(),
            traction: [1.0; 2],
            nominal_inverse: Symmetric2::inverse_of(robot.nominal_inertia()),
            viscous_friction: robot.viscous_friction,
            regions: config.terrain.regions.clone(),
            map: RegionLookup::new(&config.terrain.map),
            noise_tail: noise.tail(),
            noise,
            sensor: Sensor::new(&config.sensor, period_s, angles, config.seed),
            motor: config.motor.as_ref().map(Motor::new),
            voltage_motor: Motor::new(&config.motor.clone().unwrap_or_default()),
        })
    }

    /// Reads the wheel-speed noise from `table` (the same bits as drawing it) when the
    /// table was made for this plant's `sensor.speed_noise` and covers the periods run
    /// so far; otherwise the noise is drawn as before. Returns whether the table is read.
    pub fn use_speed_noise_table(&mut self, table: &SpeedNoiseTable) -> bool {
        self.sensor.use_speed_noise_table(table)
    }

    /// Splits each period into `substeps` RK4 steps (≥ 1) with the same held inputs:
    /// a high-accuracy solution of the same zero-order-hold problem, for checking.
    pub fn with_substeps(mut self, substeps: u32) -> Self {
        self.substeps = substeps.max(1);
        self
    }

    /// The current state (at the start of period `period_index()`).
    pub fn state(&self) -> &RobotState {
        &self.state
    }

    /// Wheel angles [φ_R, φ_L] since the start [rad].
    pub fn wheel_angles(&self) -> [f64; 2] {
        self.angles
    }

    /// Index k of the current period (number of `step` calls so far).
    pub fn period_index(&self) -> usize {
        self.k
    }

    /// Simulated time k·T_s [s].
    pub fn time(&self) -> f64 {
        self.k as f64 * self.period
    }

    /// Control period T_s [s].
    pub fn period(&self) -> f64 {
        self.period
    }

    /// The terrain noise table the plant draws from.
    pub fn noise(&self) -> &NoiseTable {
        &self.noise
    }

    /// Index of the terrain region at the current position.
    pub fn region(&self) -> usize {
        self.map.region_at(self.state.x, self.state.y)
    }

    /// Fault injection: scales the terrain's rolling resistance μ_rr and viscous drag c_v
    /// under each wheel by `scale` [-] from the next `step` on (1 = the terrain as
    /// configured, 0.1 = a wheel that lost most of its grip). σ_f is not scaled.
    ///
    /// # Errors
    /// `traction[i]` when a scale is negative or not finite; nothing is changed then.
    pub fn set_traction_scale(&mut self, scale: [f64; 2]) -> Result<(), ConfigError> {
        for (i, &x) in scale.iter().enumerate() {
            non_negative("", "traction", x)
                .map_err(|e| ConfigError::new(format!("traction[{i}]"), e.message))?;
        }
        self.traction = scale;
        Ok(())
    }

    /// The per-wheel traction scale [-] (see [`Plant::set_traction_scale`]).
    pub fn traction_scale(&self) -> [f64; 2] {
        self.traction
    }

    /// Fault injection (brown-out): the actuator delivers at most ±`limit` [N m] from the
    /// next `step` on, whatever the controller commands; `robot.torque_limit` restores it.
    ///
    /// # Errors
    /// `torque_limit` when `limit` is not finite and > 0; nothing is changed then.
    pub fn set_torque_limit(&mut self, limit: f64) -> Result<(), ConfigError> {
        positive("", "torque_limit", limit)?;
        self.dynamics = self.dynamics.clone().with_torque_limit(limit);
        Ok(())
    }

    /// The torque limit the actuator currently delivers [N m].
    pub fn torque_limit(&self) -> f64 {
        self.dynamics.torque_limit()
    }

    /// Fault injection (payload change): the plant's mass and yaw inertia become
    /// `mass_factor`·m and `inertia_factor`·I (nominal m, I) from the next `step` on, and
    /// the normal load with them. The state is kept; the disturbance d of [`StepInfo`]
    /// stays in the controller's nominal coordinates. The torque limit is kept.
    ///
    /// # Errors
    /// `robot.mass_factor` / `robot.inertia_factor` when not finite and > 0; nothing is
    /// changed then.
    pub fn set_mass_factors(
        &mut self,
        mass_factor: f64,
        inertia_factor: f64,
    ) -> Result<(), ConfigError> {
        positive("robot", "mass_factor", mass_factor)?;
        positive("robot", "inertia_factor", inertia_factor)?;
        let limit = self.dynamics.torque_limit();
        self.robot.mass_factor = mass_factor;
        self.robot.inertia_factor = inertia_factor;
        self.dynamics = Dynamics::new(&self.robot).with_torque_limit(limit);
        Ok(())
    }

    /// The robot as simulated now (mass factors after any payload change).
    pub fn robot(&self) -> &RobotConfig {
        &self.robot
    }

    /// Sensor reading of the wheel speeds at the current period [rad/s]; repeated calls
    /// within a period return the same value.
    pub fn measure(&mut self) -> [f64; 2] {
        self.sensor.read(self.state.w, self.angles)
    }

    /// The encoder counters at the current period's start (32-bit, wrapping), or `None`
    /// without an encoder: what a board's timer registers read.
    pub fn encoder_counts(&self) -> Option<[u32; 2]> {
        self.sensor.counter(self.angles)
    }

    /// The encoders' capture timer at the current period's start (32-bit, wrapping): the
    /// tick of each wheel's last count change and the tick now, or `None` without an
    /// encoder. Edges carry the encoder's edge error; times are quantised to the tick.
    pub fn encoder_edge_times(&self) -> Option<EdgeCapture> {
        self.sensor.edge_times(self.k)
    }

    /// Advances one control period with wheel torque commands `torque` [N m]: clamped to
    /// the torque limit (NaN → 0); with a motor, turned into held H-bridge voltages.
    pub fn step(&mut self, torque: [f64; 2]) -> StepInfo {
        let torque = torque.map(|t| self.dynamics.limit(t));
        let drive = match self.motor {
            Some(motor) => Drive::Voltage(
                [0, 1].map(|i| motor.bridge(motor.voltage_for(torque[i], self.state.w[i]))),
                motor,
            ),
            None => Drive::Torque(torque),
        };
        self.advance(drive)
    }

    /// Advances one control period with H-bridge voltage commands `voltage` [V], clamped
    /// to the supply (NaN → 0). Uses the configured motor, or `MotorConfig::default()`.
    pub fn step_voltage(&mut self, voltage: [f64; 2]) -> StepInfo {
        let motor = self.voltage_motor;
        self.advance(Drive::Voltage(voltage.map(|v| motor.bridge(v)), motor))
    }

    fn advance(&mut self, drive: Drive) -> StepInfo {
        let region = self.region();
        // Borrowed, not cloned: a clone copies the region's name, one allocation a period.
        let terrain = self.regions.get(region).unwrap_or(&OFF_MAP);
        let n = match self.noise.samples().get(self.k) {
            Some(&n) => n,
            None => self.noise_tail.next(),
        };
        let held = Held {
            drive,
            // × 1.0 is exact: without a traction fault the bits are those of the spec.
            coulomb: self
                .traction
                .map(|s| terrain.mu_rr * self.dynamics.normal_load * s),
            viscous: self.traction.map(|s| terrain.c_v * s),
            random: n.map(|n| terrain.sigma_f * n),
        };

        let start_angles = self.angles;
        let mut s: State = [
            self.state.x,
            self.state.y,
            self.state.theta,
            self.state.w[0],
            self.state.w[1],
            self.angles[0],
            self.angles[1],
        ];
        let w = self.state.w;
        let first = self
            .dynamics
            .advance(&mut s, &held, self.period, self.substeps);

        let model = self
            .nominal_inverse
            .apply([0, 1].map(|i| first.torque[i] - self.viscous_friction * w[i]));
        let disturbance = [first.ds[3] - model[0], first.ds[4] - model[1]];

        self.state = RobotState {
            x: s[0],
            y: s[1],
            theta: s[2],
            w: [s[3], s[4]],
        };
        self.angles = [s[5], s[6]];
        self.sensor.end_period(&PeriodMotion {
            k: self.k,
            start: start_angles,
            end: self.angles,
            w: (w, self.state.w),
            period_s: self.period,
        });
        let k = self.k;
        self.k += 1;
        StepInfo {
            region,
            disturbance,
            applied_torque: first.torque,
            contact_force: first.contact,
            k,
        }
    }
}
