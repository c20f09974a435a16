//! The simulated board's hardware: the plant crate's robot, DC motors and encoders,
//! built from the board's own robot, motor and encoder parameters (what the host loaded),
//! or from a scenario's true robot and terrain.
//!
//! Per control period: the bridges' duty becomes the motor voltage (polarity undone with
//! `motor.invert`), the plant advances one RK4 period, and the wheel angles become 16-bit
//! counter readings (`encoder.counts_per_rev` per wheel revolution, negated where
//! `encoder.invert`). When the board's parameters change, the plant is
//! rebuilt on the new values from the current pose, speeds and angles.

use ndo_smc_app::{AppParams, DriveOutput, Hardware, Wheels};
use ndo_smc_plant::{
    ConfigError, MotorConfig, Plant, PlantConfig, RobotConfig, RobotState, SensorConfig,
    TerrainConfig,
};

/// What the board's parameters do not say about the simulated world.
#[derive(Clone, Debug, PartialEq)]
pub struct SimWorld {
    /// The floor.
    pub terrain: TerrainConfig,
    /// Seed of the terrain noise.
    pub seed: u64,
    /// The robot as it really is (a scenario's preset, mismatch factors included);
    /// `None`: the robot the board's parameters describe, exactly.
    pub robot: Option<RobotConfig>,
}

impl Default for SimWorld {
    /// A flat floor without rolling resistance, the board's own robot.
    fn default() -> Self {
        Self {
            terrain: TerrainConfig::none(),
            seed: ndo_smc_plant::REFERENCE_SEED,
            robot: None,
        }
    }
}

/// The robot the board's parameters describe: nominal values, no mismatch, the larger
/// of the torque limits' magnitudes as the plant's symmetric limit.
pub fn robot_of(params: &AppParams) -> RobotConfig {
    let r = &params.robot;
    let limit = [
        r.torque_min.right,
        r.torque_min.left,
        r.torque_max.right,
        r.torque_max.left,
    ]
    .into_iter()
    .fold(0.0_f32, |m, t| m.max(t.abs()));
    RobotConfig {
        mass: f64::from(r.mass),
        yaw_inertia: f64::from(r.yaw_inertia),
        wheel_radius: f64::from(r.wheel_radius),
        track_width: f64::from(r.track_width),
        wheel_inertia: f64::from(r.wheel_inertia),
        viscous_friction: f64::from(r.viscous_friction),
        com_offset: 0.0,
        torque_limit: f64::from(limit),
        mass_factor: 1.0,
        inertia_factor: 1.0,
    }
}

/// The board's motor parameters as the plant's motor.
pub fn motor_of(params: &AppParams) -> MotorConfig {
    let m = &params.motor;
    MotorConfig {
        resistance: f64::from(m.resistance),
        torque_constant: f64::from(m.torque_constant),
        back_emf_constant: f64::from(m.back_emf_constant),
        gear_ratio: f64::from(m.gear_ratio),
        gear_efficiency: f64::from(m.gear_efficiency),
        supply_voltage: f64::from(m.supply_voltage),
    }
}

/// Which way each motor and encoder is wired: `true` where positive duty turns the wheel
/// backwards (motor) or a forward turn counts down (encoder). The board's parameters
/// must say the same for the loop to close the right way.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Wiring {
    /// Per wheel: the bridge turns the wheel backwards for positive duty.
    pub motor_invert: Wheels<bool>,
    /// Per wheel: the count decreases when the wheel turns forwards.
    pub encoder_invert: Wheels<bool>,
}

impl Wiring {
    /// The wiring `params` describe (a robot built as its parameters say).
    pub fn of(params: &AppParams) -> Self {
        Self {
            motor_invert: params.motor.invert.into(),
            encoder_invert: params.encoder.invert.into(),
        }
    }
}

/// The plant, its motors and encoders, as the app's [`Hardware`].
#[derive(Clone, Debug)]
pub struct SimRobot {
    world: SimWorld,
    period_s: f64,
    /// The parameters the plant was built from.
    params: AppParams,
    /// How the simulated motors and encoders are wired: a property of the robot, not of
    /// the parameters, so a wrong `motor.invert` or `encoder.invert` on the board makes
    /// the wheel run away as on a real robot.
    wiring: Wiring,
    plant: Plant,
    /// Wheel angles of earlier plants (before a rebuild) [rad].
    angle_offset: [f64; 2],
    /// Bridge voltages held over the next period, wheel coordinates \[V\].
    voltage: [f64; 2],
    /// `true` while the bridges are off: the voltage follows the back-EMF (no current).
    coasting: bool,
    now_us: u32,
}

impl SimRobot {
    /// At rest at the origin, heading +x, on `world`, as `params` describe the board,
    /// wired as they say ([`Wiring::of`]).
    ///
    /// # Errors
    /// [`ConfigError`] naming the field if the parameters make no valid plant.
    pub fn new(world: SimWorld, params: &AppParams, period_s: f64) -> Result<Self, ConfigError> {
        let plant = build(&world, params, period_s, RobotState::default())?;
        Ok(Self {
            world,
            period_s,
            params: *params,
            wiring: Wiring::of(params),
            plant,
            angle_offset: [0.0; 2],
            voltage: [0.0; 2],
            coasting: false,
            now_us: 0,
        })
    }

    /// Follows the board's parameters: rebuilds the plant if they changed. A set of
    /// parameters that makes no valid plant (the board validated them, so this is rare)
    /// keeps the old plant.
    pub fn follow(&mut self, params: &AppParams) {
        if *params == self.params {
            return;
        }
        let state = *self.plant.state();
        if let Ok(plant) = build(&self.world, params, self.period_s, state) {
            let angles = self.plant.wheel_angles();
            self.angle_offset = [0, 1].map(|i| self.angle_offset[i] + angles[i]);
            self.plant = plant;
        }
        self.params = *params;
    }

    /// Rewires the motors and encoders (a swapped lead or encoder channel).
    pub fn rewire(&mut self, wiring: Wiring) {
        self.wiring = wiring;
    }

    /// How the motors and encoders are wired.
    pub fn wiring(&self) -> Wiring {
        self.wiring
    }

    /// Advances one control period `dt_us` \[µs\] with the outputs last written.
    pub fn advance(&mut self, dt_us: u32) {
        let voltage = if self.coasting {
            let m = motor_of(&self.params);
            let w = self.plant.state().w;
            w.map(|w| m.back_emf_constant * m.gear_ratio * w)
        } else {
            self.voltage
        };
        self.plant.step_voltage(voltage);
        self.now_us = self.now_us.wrapping_add(dt_us);
    }

    /// Pose and wheel speeds of the simulated robot.
    pub fn state(&self) -> &RobotState {
        self.plant.state()
    }

    /// Wheel angles since start-up `[right, left]` [rad].
    pub fn wheel_angles(&self) -> [f64; 2] {
        let a = self.plant.wheel_angles();
        [0, 1].map(|i| self.angle_offset[i] + a[i])
    }
}

fn build(
    world: &SimWorld,
    params: &AppParams,
    period_s: f64,
    initial: RobotState,
) -> Result<Plant, ConfigError> {
    let config = PlantConfig {
        robot: world.robot.clone().unwrap_or_else(|| robot_of(params)),
        terrain: world.terrain.clone(),
        sensor: SensorConfig::default(),
        motor: Some(motor_of(params)),
        seed: world.seed,
    };
    // Noise beyond the table comes from the generator's tail: nothing to precompute.
    Plant::new(&config, period_s, 0, initial)
}

impl Hardware for SimRobot {
    fn read_encoders(&mut self) -> Wheels<u16> {
        let e = &self.params.encoder;
        let per_rad = f64::from(e.counts_per_rev) / std::f64::consts::TAU;
        let angles = self.wheel_angles();
        #[allow(clippy::cast_possible_truncation)] // a wrapping 16-bit counter
        let count = |angle: f64, invert: bool| {
            let c = (angle * per_rad).round() as i64;
            (if invert { -c } else { c }) as u16
        };
        let invert = self.wiring.encoder_invert;
        Wheels::new(
            count(angles[0], invert.right),
            count(angles[1], invert.left),
        )
    }

    fn write_outputs(&mut self, output: DriveOutput) {
        let m = &self.params.motor;
        let invert = self.wiring.motor_invert;
        let supply = f64::from(m.supply_voltage);
        let wheel = |duty: f32, invert: bool| {
            let d = f64::from(duty);
            supply * if invert { -d } else { d }
        };
        (self.voltage, self.coasting) = match output {
            DriveOutput::Run(d) => (
                [wheel(d.right, invert.right), wheel(d.left, invert.left)],
                false,
            ),
            // Braking shorts the motor: zero volts, the back-EMF damps.
            DriveOutput::Brake => ([0.0; 2], false),
            DriveOutput::Coast => ([0.0; 2], true),
        };
    }

    fn now_us(&mut self) -> u32 {
        self.now_us
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    /// Wheel speed after `periods` at a fixed duty [rad/s].
    fn spin_up(robot: &mut SimRobot, periods: u32) -> f64 {
        for _ in 0..periods {
            robot.write_outputs(DriveOutput::Run(Wheels::new(0.2, -0.2)));
            robot.advance(1000);
        }
        robot.state().w[0]
    }

    #[test]
    fn the_plant_follows_the_parameters_the_board_holds() {
        let light = AppParams::default();
        let mut heavy = light;
        heavy.robot.mass *= 4.0;
        heavy.robot.yaw_inertia *= 4.0;
        let mut a = SimRobot::new(SimWorld::default(), &light, 1e-3).unwrap();
        let mut b = SimRobot::new(SimWorld::default(), &light, 1e-3).unwrap();
        b.follow(&heavy);
        let (wa, wb) = (spin_up(&mut a, 50), spin_up(&mut b, 50));
        // Same duty, the same motor: the heavier robot is slower after 50 ms.
        assert!(wa > 0.0 && wb > 0.0 && wb < 0.7 * wa, "{wa} vs {wb}");
        // The mirrored left bridge drives the left wheel forwards too.
        assert!((a.state().w[0] - a.state().w[1]).abs() < 1e-9);
    }

    #[test]
    fn the_wiring_is_the_robot_s_and_does_not_follow_the_parameters() {
        let params = AppParams::default();
        let mut robot = SimRobot::new(SimWorld::default(), &params, 1e-3).unwrap();
        let mut told_otherwise = params;
        told_otherwise.encoder.invert = [true, true];
        told_otherwise.motor.invert = [true, true];
        robot.follow(&told_otherwise);
        assert_eq!(robot.wiring(), Wiring::of(&params));
        let before = robot.read_encoders();
        spin_up(&mut robot, 50);
        let after = robot.read_encoders();
        // Wired as the defaults say: the right wheel counts up, the mirrored left down.
        assert!(after.right.wrapping_sub(before.right).cast_signed() > 0);
        assert!(after.left.wrapping_sub(before.left).cast_signed() < 0);
        // A swapped right encoder channel counts the other way.
        robot.rewire(Wiring {
            encoder_invert: Wheels::new(true, true),
            ..Wiring::of(&params)
        });
        let a = robot.read_encoders();
        spin_up(&mut robot, 50);
        let b = robot.read_encoders();
        assert!(b.right.wrapping_sub(a.right).cast_signed() < 0);
    }

    #[test]
    fn encoder_counts_follow_the_resolution_direction_and_survive_a_rebuild() {
        let mut p = AppParams::default();
        let mut r = SimRobot::new(SimWorld::default(), &p, 1e-3).unwrap();
        spin_up(&mut r, 200);
        let angles = r.wheel_angles();
        let per_rad = 8192.0 * 20.0 / std::f64::consts::TAU;
        let c = r.read_encoders();
        #[allow(clippy::cast_possible_truncation)]
        let expect = |a: f64| (a * per_rad).round() as i64 as u16;
        assert_eq!(c.right, expect(angles[0]));
        // The left encoder is mirrored in the defaults.
        assert_eq!(c.left, expect(-angles[1]));
        // A new encoder resolution rebuilds nothing of the motion: the angles carry on.
        p.encoder.counts_per_rev = 4096;
        r.follow(&p);
        assert_eq!(r.wheel_angles(), angles);
        assert_eq!(r.read_encoders().right, expect(angles[0] / 40.0));
    }
}
