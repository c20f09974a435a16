//! The node's parameters: a TOML file's `[node]` table (and optionally a `[robot]` table,
//! the same table as a scenario's `[robots.NAME]`), then `--set KEY=VALUE` overrides.
//!
//! Every key has a default (below); an unknown key, a wrong type or a value out of range
//! is a [`ParamError`] naming the key.

use std::path::Path;

use ndo_smc_plant::RobotConfig;
use serde::Deserialize;

/// Why the parameters were not taken.
#[derive(Debug, thiserror::Error)]
pub enum ParamError {
    /// Reading the file.
    #[error("{file}: {source}")]
    Read {
        /// The file.
        file: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// TOML syntax, an unknown key or a wrong type (the message names it).
    #[error("{origin}: {message}")]
    Parse {
        /// The file or `--set`.
        origin: String,
        /// The parser's message.
        message: String,
    },
    /// A value out of range.
    #[error("node.{key}: {message}")]
    Range {
        /// The key.
        key: &'static str,
        /// What is wrong.
        message: String,
    },
    /// A `--set` without `=`.
    #[error("--set {0}: expected KEY=VALUE (a key of the [node] table)")]
    Override(String),
}

/// The `[node]` table: topics, frames, rates, limits, covariances and arming.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NodeParams {
    /// Node name.
    pub node_name: String,
    /// Node namespace.
    pub namespace: String,
    /// `/cmd_vel` is `geometry_msgs/msg/TwistStamped` instead of `Twist`.
    pub use_stamped_vel: bool,
    /// Stop (ramp to zero under the limits) when no command came for this long \[s\].
    pub cmd_vel_timeout_s: f64,
    /// Rate of `/odom`, `/tf` and `/joint_states` \[Hz\].
    pub publish_rate_hz: f64,
    /// Rate the wheel command is sent to the board at, besides on every `/cmd_vel` \[Hz\].
    pub command_rate_hz: f64,
    /// Rate of `/diagnostics` \[Hz\].
    pub diagnostics_rate_hz: f64,
    /// Telemetry rate asked of the board \[Hz\] (50 ..= 500, a divisor of its control
    /// rate); 0 keeps the board's setting.
    pub telemetry_rate_hz: u16,
    /// Publish `odom_frame_id → base_frame_id` on `/tf`.
    pub enable_odom_tf: bool,
    /// The odometry frame.
    pub odom_frame_id: String,
    /// The robot's frame.
    pub base_frame_id: String,
    /// `/joint_states` names, right wheel.
    pub right_wheel_joint: String,
    /// `/joint_states` names, left wheel.
    pub left_wheel_joint: String,
    /// Diagonal of the pose covariance (x, y, z, roll, pitch, yaw) \[m², rad²\].
    pub pose_covariance_diagonal: [f64; 6],
    /// Diagonal of the twist covariance \[m²/s², rad²/s²\].
    pub twist_covariance_diagonal: [f64; 6],
    /// Largest |v| commanded \[m/s\].
    pub max_linear_velocity: f64,
    /// Largest |dv/dt| commanded \[m/s²\].
    pub max_linear_acceleration: f64,
    /// Largest |ω| commanded \[rad/s\].
    pub max_angular_velocity: f64,
    /// Largest |dω/dt| commanded \[rad/s²\].
    pub max_angular_acceleration: f64,
    /// Accept `data: true` on the arm topic (a disarm is always accepted).
    pub allow_arming: bool,
}

impl Default for NodeParams {
    fn default() -> Self {
        Self {
            node_name: "ndo_smc_driver".to_owned(),
            namespace: "/".to_owned(),
            use_stamped_vel: false,
            cmd_vel_timeout_s: 0.5,
            publish_rate_hz: 50.0,
            command_rate_hz: 50.0,
            diagnostics_rate_hz: 1.0,
            telemetry_rate_hz: 100,
            enable_odom_tf: true,
            odom_frame_id: "odom".to_owned(),
            base_frame_id: "base_link".to_owned(),
            right_wheel_joint: "right_wheel_joint".to_owned(),
            left_wheel_joint: "left_wheel_joint".to_owned(),
            pose_covariance_diagonal: [0.001, 0.001, 1e6, 1e6, 1e6, 0.01],
            twist_covariance_diagonal: [0.001, 0.001, 1e6, 1e6, 1e6, 0.01],
            max_linear_velocity: 1.0,
            max_linear_acceleration: 1.0,
            max_angular_velocity: 2.0,
            max_angular_acceleration: 4.0,
            allow_arming: false,
        }
    }
}

/// The file's tables.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    #[serde(default)]
    node: Option<toml::Table>,
    robot: Option<RobotConfig>,
}

/// The node's parameters and, if the file had one, its robot.
#[derive(Clone, Debug, PartialEq)]
pub struct Loaded {
    /// The `[node]` table.
    pub node: NodeParams,
    /// The `[robot]` table: its wheel radius and track width are the odometry's
    /// geometry; without it, the board's own robot parameters are.
    pub robot: Option<RobotConfig>,
}

/// Reads `file` (if any), applies `overrides` (`KEY=VALUE`, the value in TOML syntax;
/// a bare word is taken as a string) and checks the ranges.
///
/// # Errors
/// [`ParamError`] naming the file, key or override.
pub fn load(file: Option<&Path>, overrides: &[String]) -> Result<Loaded, ParamError> {
    let (mut node, robot, origin) = match file {
        Some(path) => {
            let origin = path.display().to_string();
            let text = std::fs::read_to_string(path).map_err(|source| ParamError::Read {
                file: origin.clone(),
                source,
            })?;
            let f: File = toml::from_str(&text).map_err(|e| ParamError::Parse {
                origin: origin.clone(),
                message: e.message().to_owned(),
            })?;
            (f.node.unwrap_or_default(), f.robot, origin)
        }
        None => (toml::Table::new(), None, "parameters".to_owned()),
    };
    for o in overrides {
        let (key, value) = o
            .split_once('=')
            .ok_or_else(|| ParamError::Override(o.clone()))?;
        let value = toml::from_str::<toml::Table>(&format!("v = {value}"))
            .ok()
            .and_then(|mut t| t.remove("v"))
            .unwrap_or_else(|| toml::Value::String(value.to_owned()));
        node.insert(key.trim().to_owned(), value);
    }
    let node =
        NodeParams::deserialize(toml::Value::Table(node)).map_err(|e| ParamError::Parse {
            origin: if overrides.is_empty() {
                origin
            } else {
                format!("{origin} with --set")
            },
            message: format!("[node] {}", e.message()),
        })?;
    node.check()?;
    Ok(Loaded { node, robot })
}

impl NodeParams {
    /// Range checks.
    ///
    /// # Errors
    /// [`ParamError::Range`] naming the first bad key.
    pub fn check(&self) -> Result<(), ParamError> {
        let positive = [
            ("cmd_vel_timeout_s", self.cmd_vel_timeout_s),
            ("publish_rate_hz", self.publish_rate_hz),
            ("command_rate_hz", self.command_rate_hz),
            ("diagnostics_rate_hz", self.diagnostics_rate_hz),
            ("max_linear_velocity", self.max_linear_velocity),
            ("max_linear_acceleration", self.max_linear_acceleration),
            ("max_angular_velocity", self.max_angular_velocity),
            ("max_angular_acceleration", self.max_angular_acceleration),
        ];
        for (key, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(ParamError::Range {
                    key,
                    message: format!("must be a finite number > 0, got {v}"),
                });
            }
        }
        for (key, rate) in [
            ("publish_rate_hz", self.publish_rate_hz),
            ("command_rate_hz", self.command_rate_hz),
        ] {
            if rate > 1000.0 {
                return Err(ParamError::Range {
                    key,
                    message: format!("must be at most 1000 Hz, got {rate}"),
                });
            }
        }
        let diagonals = [
            ("pose_covariance_diagonal", self.pose_covariance_diagonal),
            ("twist_covariance_diagonal", self.twist_covariance_diagonal),
        ];
        for (key, d) in diagonals {
            if d.iter().any(|v| !(v.is_finite() && *v >= 0.0)) {
                return Err(ParamError::Range {
                    key,
                    message: format!("every entry must be finite and ≥ 0, got {d:?}"),
                });
            }
        }
        let frames = [
            ("odom_frame_id", &self.odom_frame_id),
            ("base_frame_id", &self.base_frame_id),
            ("node_name", &self.node_name),
        ];
        for (key, f) in frames {
            if f.is_empty() {
                return Err(ParamError::Range {
                    key,
                    message: "must not be empty".to_owned(),
                });
            }
        }
        Ok(())
    }

    /// A 6×6 row-major covariance with `diagonal` on its diagonal.
    pub fn covariance(diagonal: [f64; 6]) -> [f64; 36] {
        let mut c = [0.0; 36];
        for (i, d) in diagonal.into_iter().enumerate() {
            if let Some(slot) = c.get_mut(i * 7) {
                *slot = d;
            }
        }
        c
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::panic)]
    use super::*;

    fn file(text: &str) -> tempfile::NamedTempFile {
        let f = tempfile::NamedTempFile::new().unwrap();
        std::fs::write(f.path(), text).unwrap();
        f
    }

    #[test]
    fn the_file_then_the_overrides_set_the_values() {
        let f = file(
            "[node]\nodom_frame_id = \"map_odom\"\npublish_rate_hz = 20.0\n\
             [robot]\npreset = \"paper-figures\"\nwheel_radius = 0.08\ntrack_width = 0.4\n",
        );
        let l = load(
            Some(f.path()),
            &["publish_rate_hz=25.0".into(), "base_frame_id=base".into()],
        )
        .unwrap();
        assert_eq!(l.node.odom_frame_id, "map_odom");
        assert_eq!(l.node.publish_rate_hz, 25.0);
        assert_eq!(l.node.base_frame_id, "base");
        let r = l.robot.unwrap();
        assert_eq!((r.wheel_radius, r.track_width), (0.08, 0.4));
    }

    #[test]
    fn bad_keys_types_and_ranges_are_named() {
        let f = file("[node]\npublish_rate = 20.0\n");
        let e = load(Some(f.path()), &[]).unwrap_err().to_string();
        assert!(e.contains("publish_rate"), "{e}");
        let e = load(None, &["cmd_vel_timeout_s=-1.0".into()])
            .unwrap_err()
            .to_string();
        assert!(e.contains("node.cmd_vel_timeout_s"), "{e}");
        let e = load(None, &["allow_arming=maybe".into()])
            .unwrap_err()
            .to_string();
        assert!(e.contains("allow_arming") || e.contains("bool"), "{e}");
        let e = load(None, &["publish_rate_hz".into()])
            .unwrap_err()
            .to_string();
        assert!(e.contains("KEY=VALUE"), "{e}");
    }
}
