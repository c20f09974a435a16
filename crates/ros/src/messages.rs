//! The published messages, from the node's state.

use ndo_smc_host::kinematics::Odometry as Pose2;
use ndo_smc_host::protocol::{DriveState, FaultFlags, LinkCounters, Telemetry};
use ros2_client::builtin_interfaces::Time;

use crate::msg::diagnostic::{DiagnosticArray, DiagnosticStatus, KeyValue};
use crate::msg::geometry::{
    Point, Pose, PoseWithCovariance, Quaternion, Transform, TransformStamped, Twist,
    TwistWithCovariance, Vector3,
};
use crate::msg::nav::Odometry;
use crate::msg::sensor::JointState;
use crate::msg::std_msgs::Header;
use crate::msg::tf::TfMessage;
use crate::params::NodeParams;

fn header(stamp: Time, frame: &str) -> Header {
    Header {
        stamp,
        frame_id: frame.to_owned(),
    }
}

/// `/odom`: the pose in the odometry frame, the twist (v \[m/s\], ω \[rad/s\]) in the
/// robot's frame.
pub fn odometry(p: &NodeParams, stamp: Time, pose: Pose2, twist: (f64, f64)) -> Odometry {
    Odometry {
        header: header(stamp, &p.odom_frame_id),
        child_frame_id: p.base_frame_id.clone(),
        pose: PoseWithCovariance {
            pose: Pose {
                position: Point {
                    x: pose.x,
                    y: pose.y,
                    z: 0.0,
                },
                orientation: Quaternion::from_yaw(pose.theta),
            },
            covariance: NodeParams::covariance(p.pose_covariance_diagonal),
        },
        twist: TwistWithCovariance {
            twist: Twist {
                linear: Vector3 {
                    x: twist.0,
                    ..Vector3::default()
                },
                angular: Vector3 {
                    z: twist.1,
                    ..Vector3::default()
                },
            },
            covariance: NodeParams::covariance(p.twist_covariance_diagonal),
        },
    }
}

/// `/tf`: odometry frame → robot frame.
pub fn transform(p: &NodeParams, stamp: Time, pose: Pose2) -> TfMessage {
    TfMessage {
        transforms: vec![TransformStamped {
            header: header(stamp, &p.odom_frame_id),
            child_frame_id: p.base_frame_id.clone(),
            transform: Transform {
                translation: Vector3 {
                    x: pose.x,
                    y: pose.y,
                    z: 0.0,
                },
                rotation: Quaternion::from_yaw(pose.theta),
            },
        }],
    }
}

/// `/joint_states`: wheel angles [rad], speeds [rad/s] and torques [N m], right then left.
pub fn joints(p: &NodeParams, stamp: Time, angles: [f64; 2], t: &Telemetry) -> JointState {
    JointState {
        header: header(stamp, &p.base_frame_id),
        name: vec![p.right_wheel_joint.clone(), p.left_wheel_joint.clone()],
        position: angles.to_vec(),
        velocity: t.w.iter().map(|&w| f64::from(w)).collect(),
        effort: t.torque.iter().map(|&x| f64::from(x)).collect(),
    }
}

/// What `/diagnostics` reports besides the telemetry.
#[derive(Clone, Debug, Default)]
pub struct LinkReport {
    /// The board's name and firmware.
    pub hardware_id: String,
    /// Telemetry samples per second over the last report interval \[Hz\].
    pub telemetry_rate_hz: f64,
    /// Host-side frames dropped.
    pub host_dropped: u64,
    /// References the board refused.
    pub references_refused: u64,
    /// cmd_vel → command latency, median and p99 \[µs\], if any.
    pub latency_us: Option<(f64, f64)>,
    /// `true` while no /cmd_vel came within the timeout.
    pub cmd_vel_timed_out: bool,
}

fn kv(key: &str, value: impl ToString) -> KeyValue {
    KeyValue {
        key: key.to_owned(),
        value: value.to_string(),
    }
}

/// `/diagnostics`: drive state, faults, link statistics, telemetry rate.
pub fn diagnostics(stamp: Time, t: Option<&Telemetry>, r: &LinkReport) -> DiagnosticArray {
    let (level, message) = match t.map(|t| t.state) {
        None => (DiagnosticStatus::STALE, "no telemetry".to_owned()),
        Some(DriveState::Running) => (DiagnosticStatus::OK, "running".to_owned()),
        Some(DriveState::Disarmed) => (DiagnosticStatus::OK, "disarmed".to_owned()),
        Some(DriveState::LinkLost) => {
            (DiagnosticStatus::WARN, "stopped after link loss".to_owned())
        }
        Some(DriveState::Faulted) => (DiagnosticStatus::ERROR, "faulted".to_owned()),
        Some(DriveState::OpenLoop) => (
            DiagnosticStatus::WARN,
            "open-loop commissioning test".to_owned(),
        ),
    };
    let mut values = vec![
        kv("telemetry_rate_hz", format!("{:.1}", r.telemetry_rate_hz)),
        kv("cmd_vel_timed_out", r.cmd_vel_timed_out),
        kv("host_frames_dropped", r.host_dropped),
        kv("references_refused", r.references_refused),
    ];
    if let Some((median, p99)) = r.latency_us {
        values.push(kv("cmd_vel_latency_median_us", format!("{median:.0}")));
        values.push(kv("cmd_vel_latency_p99_us", format!("{p99:.0}")));
    }
    if let Some(t) = t {
        values.push(kv("faults", fault_names(t.faults)));
        values.push(kv("command_age_ms", t.command_age_ms));
        let LinkCounters {
            accepted,
            dropped,
            refused,
            queue_full,
            telemetry_dropped,
            uart_overrun,
            uart_framing,
            uart_noise,
            dma_laps,
        } = t.link;
        values.push(kv("board_requests_accepted", accepted));
        values.push(kv("board_frames_dropped", dropped));
        values.push(kv("board_requests_refused", refused));
        values.push(kv("board_queue_full", queue_full));
        values.push(kv("board_telemetry_dropped", telemetry_dropped));
        values.push(kv("board_uart_overrun", uart_overrun));
        values.push(kv("board_uart_framing", uart_framing));
        values.push(kv("board_uart_noise", uart_noise));
        values.push(kv("board_dma_laps", dma_laps));
    }
    DiagnosticArray {
        header: header(stamp, ""),
        status: vec![DiagnosticStatus {
            level,
            name: "ndo_smc: wheel drive".to_owned(),
            message,
            hardware_id: r.hardware_id.clone(),
            values,
        }],
    }
}

/// The names of the set fault flags, comma-separated, or `none`.
pub fn fault_names(f: FaultFlags) -> String {
    let names: Vec<&str> = FaultFlags::NAMES
        .iter()
        .filter(|(bit, _)| f.has(*bit))
        .map(|(_, n)| *n)
        .collect();
    if names.is_empty() {
        "none".to_owned()
    } else {
        names.join(",")
    }
}
