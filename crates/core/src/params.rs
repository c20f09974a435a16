//! Physical robot parameters (the builder input of the nominal model).

use crate::Wheels;

/// Physical parameters of a differential-drive robot, as the controller believes them.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct RobotParams {
    /// Total mass m \[kg\], > 0.
    pub mass: f32,
    /// Yaw moment of inertia about the centre I [kg m²], > 0.
    pub yaw_inertia: f32,
    /// Wheel radius r \[m\], > 0.
    pub wheel_radius: f32,
    /// Track width b, contact point to contact point \[m\], > 0.
    pub track_width: f32,
    /// Reflected inertia of each wheel with motor and gearbox I_w [kg m²], ≥ 0.
    pub wheel_inertia: f32,
    /// Known viscous friction per wheel b_w [N m s/rad], ≥ 0.
    pub viscous_friction: f32,
    /// Lowest torque each wheel's drive accepts [N m].
    pub torque_min: Wheels<f32>,
    /// Highest torque each wheel's drive accepts [N m]; above `torque_min`.
    pub torque_max: Wheels<f32>,
}

impl RobotParams {
    /// The `paper-figures` preset (spec §2, the default): r = 0.05 m, so that Fig. 7's
    /// ~16 rad/s wheel speeds match v = 0.8 m/s.
    pub const fn paper_figures() -> Self {
        Self {
            mass: 15.0,
            yaw_inertia: 0.27,
            wheel_radius: 0.05,
            track_width: 0.05,
            wheel_inertia: 0.0075,
            viscous_friction: 0.005,
            torque_min: Wheels::new(-3.0, -3.0),
            torque_max: Wheels::new(3.0, 3.0),
        }
    }

    /// The `paper-table` preset (spec §2): Table 1 as printed, r = 0.03 m.
    pub const fn paper_table() -> Self {
        Self {
            wheel_radius: 0.03,
            ..Self::paper_figures()
        }
    }
}

impl Default for RobotParams {
    /// [`RobotParams::paper_figures`].
    fn default() -> Self {
        Self::paper_figures()
    }
}
