//! The robot's physical parameters, the paper's two presets, and the wheel-space inertia.

use crate::error::{ConfigError, finite, non_negative, positive};
use serde::{Deserialize, Serialize};

/// The spec's two readings of the paper's Table 1 (spec §1 erratum 1, §2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Preset {
    /// Wheel radius 0.05 m, consistent with the paper's figures (≈16 rad/s at 0.8 m/s). Default.
    #[default]
    PaperFigures,
    /// Wheel radius 0.03 m, as printed in the paper's Table 1.
    PaperTable,
}

/// Physical parameters of the differential-drive robot.
///
/// `mass` and `yaw_inertia` are the **nominal** values (the controller's model); the
/// simulated plant uses them multiplied by `mass_factor` and `inertia_factor`. In TOML,
/// `preset = "paper-table"` selects the base values and any other field overrides one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "RobotToml")]
pub struct RobotConfig {
    /// Nominal body mass m [kg].
    pub mass: f64,
    /// Nominal yaw inertia I about the wheel-axle midpoint [kg m²] (about the CoM when
    /// `com_offset` = 0).
    pub yaw_inertia: f64,
    /// Wheel radius r [m].
    pub wheel_radius: f64,
    /// Track width b, contact point to contact point [m].
    pub track_width: f64,
    /// Reflected motor + gearbox + wheel inertia I_w per wheel [kg m²], folded into M.
    pub wheel_inertia: f64,
    /// Known viscous friction b_w per wheel [N m s/rad].
    pub viscous_friction: f64,
    /// Centre-of-mass offset d_c ahead of the wheel axle [m]; non-zero adds Coriolis terms.
    pub com_offset: f64,
    /// Symmetric wheel torque limit per wheel [N m]: applied torque is clamped to ±this.
    pub torque_limit: f64,
    /// Plant mass / nominal mass [-] (1.1: the controller's model is 10 % light).
    pub mass_factor: f64,
    /// Plant yaw inertia / nominal yaw inertia [-].
    pub inertia_factor: f64,
}

impl Default for RobotConfig {
    fn default() -> Self {
        Self::preset(Preset::default())
    }
}

impl RobotConfig {
    /// The parameters of spec §2 for `preset`, with the 1.1 mismatch factors.
    pub fn preset(preset: Preset) -> Self {
        let wheel_radius = match preset {
            Preset::PaperFigures => 0.05,
            Preset::PaperTable => 0.03,
        };
        Self {
            mass: 15.0,
            yaw_inertia: 0.27,
            wheel_radius,
            track_width: 0.05,
            wheel_inertia: 0.0075,
            viscous_friction: 0.005,
            com_offset: 0.0,
            torque_limit: 3.0,
            mass_factor: 1.1,
            inertia_factor: 1.1,
        }
    }

    /// Mass of the simulated plant, m·mass_factor [kg].
    pub fn plant_mass(&self) -> f64 {
        self.mass * self.mass_factor
    }

    /// Yaw inertia of the simulated plant, I·inertia_factor [kg m²].
    pub fn plant_yaw_inertia(&self) -> f64 {
        self.yaw_inertia * self.inertia_factor
    }

    /// Wheel map T with η = [v, ω] = T·w, w = [w_R, w_L] [rad/s].
    pub fn wheel_map(&self) -> [[f64; 2]; 2] {
        let r = self.wheel_radius;
        let b = self.track_width;
        [[r / 2.0, r / 2.0], [r / b, -r / b]]
    }

    /// Nominal wheel-space inertia M_n = Tᵀ·diag(m, I)·T + I_w·I₂ [kg m²].
    pub fn nominal_inertia(&self) -> [[f64; 2]; 2] {
        self.wheel_space_inertia(self.mass, self.yaw_inertia)
    }

    /// Plant wheel-space inertia M_p = M(m·mass_factor, I·inertia_factor) [kg m²].
    pub fn plant_inertia(&self) -> [[f64; 2]; 2] {
        self.wheel_space_inertia(self.plant_mass(), self.plant_yaw_inertia())
    }

    /// M(m, I) = Tᵀ·diag(m, I)·T + I_w·I₂, written out for the 2×2 case.
    fn wheel_space_inertia(&self, mass: f64, yaw_inertia: f64) -> [[f64; 2]; 2] {
        let [[a, _], [c, _]] = self.wheel_map();
        // T = [[a, a], [c, −c]]: TᵀDT = [[m a² + I c², m a² − I c²], [same, m a² + I c²]].
        let forward = mass * a * a;
        let yaw = yaw_inertia * c * c;
        let diagonal = forward + yaw + self.wheel_inertia;
        let coupling = forward - yaw;
        [[diagonal, coupling], [coupling, diagonal]]
    }

    /// Checks every field; `path` is the table's own path (e.g. `robot`).
    pub fn validate_at(&self, path: &str) -> Result<(), ConfigError> {
        positive(path, "mass", self.mass)?;
        positive(path, "yaw_inertia", self.yaw_inertia)?;
        positive(path, "wheel_radius", self.wheel_radius)?;
        positive(path, "track_width", self.track_width)?;
        non_negative(path, "wheel_inertia", self.wheel_inertia)?;
        non_negative(path, "viscous_friction", self.viscous_friction)?;
        finite(path, "com_offset", self.com_offset)?;
        positive(path, "torque_limit", self.torque_limit)?;
        positive(path, "mass_factor", self.mass_factor)?;
        positive(path, "inertia_factor", self.inertia_factor)?;
        Ok(())
    }
}

/// The TOML form: an optional preset plus optional overrides of each field.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RobotToml {
    preset: Option<Preset>,
    mass: Option<f64>,
    yaw_inertia: Option<f64>,
    wheel_radius: Option<f64>,
    track_width: Option<f64>,
    wheel_inertia: Option<f64>,
    viscous_friction: Option<f64>,
    com_offset: Option<f64>,
    torque_limit: Option<f64>,
    mass_factor: Option<f64>,
    inertia_factor: Option<f64>,
}

impl From<RobotToml> for RobotConfig {
    fn from(t: RobotToml) -> Self {
        let base = RobotConfig::preset(t.preset.unwrap_or_default());
        Self {
            mass: t.mass.unwrap_or(base.mass),
            yaw_inertia: t.yaw_inertia.unwrap_or(base.yaw_inertia),
            wheel_radius: t.wheel_radius.unwrap_or(base.wheel_radius),
            track_width: t.track_width.unwrap_or(base.track_width),
            wheel_inertia: t.wheel_inertia.unwrap_or(base.wheel_inertia),
            viscous_friction: t.viscous_friction.unwrap_or(base.viscous_friction),
            com_offset: t.com_offset.unwrap_or(base.com_offset),
            torque_limit: t.torque_limit.unwrap_or(base.torque_limit),
            mass_factor: t.mass_factor.unwrap_or(base.mass_factor),
            inertia_factor: t.inertia_factor.unwrap_or(base.inertia_factor),
        }
    }
}
