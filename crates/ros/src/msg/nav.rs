//! `nav_msgs`.

use serde::{Deserialize, Serialize};

use super::geometry::{PoseWithCovariance, TwistWithCovariance};
use super::ros_type;
use super::std_msgs::Header;

/// `nav_msgs/msg/Odometry`: the pose in `header.frame_id`, the twist in `child_frame_id`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Odometry {
    /// Stamp and the odometry frame.
    pub header: Header,
    /// The robot's frame.
    pub child_frame_id: String,
    /// Pose \[m, rad\].
    pub pose: PoseWithCovariance,
    /// Twist \[m/s, rad/s\].
    pub twist: TwistWithCovariance,
}
ros_type!(Odometry, "nav_msgs", "Odometry");
