//! `sensor_msgs`.

use serde::{Deserialize, Serialize};

use super::ros_type;
use super::std_msgs::Header;

/// `sensor_msgs/msg/JointState`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JointState {
    /// Stamp.
    pub header: Header,
    /// Joint names.
    pub name: Vec<String>,
    /// Angles \[rad\].
    pub position: Vec<f64>,
    /// Speeds \[rad/s\].
    pub velocity: Vec<f64>,
    /// Torques \[N m\].
    pub effort: Vec<f64>,
}
ros_type!(JointState, "sensor_msgs", "JointState");
