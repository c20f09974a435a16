//! `std_msgs` and `builtin_interfaces`.

use serde::{Deserialize, Serialize};

use super::ros_type;

/// `builtin_interfaces/msg/Time`: seconds and nanoseconds since the Unix epoch.
pub use ros2_client::builtin_interfaces::Time;

/// `std_msgs/msg/Header`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// When the data was taken.
    pub stamp: Time,
    /// The frame the data is in.
    pub frame_id: String,
}

/// `std_msgs/msg/Bool`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Bool {
    /// The value.
    pub data: bool,
}
ros_type!(Bool, "std_msgs", "Bool");
