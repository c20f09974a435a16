//! The ROS 2 messages the node speaks, as serde structures in their IDL field order
//! (CDR is positional). Each type names its ROS 2 package and type through [`RosType`].

pub mod diagnostic;
pub mod geometry;
pub mod nav;
pub mod sensor;
pub mod std_msgs;
pub mod tf;

/// A message type's ROS 2 name: package and type, as in `geometry_msgs/msg/Twist`
/// (DDS: `geometry_msgs::msg::dds_::Twist_`).
pub trait RosType {
    /// The package, e.g. `geometry_msgs`.
    const PACKAGE: &'static str;
    /// The type, e.g. `Twist`.
    const NAME: &'static str;
}

macro_rules! ros_type {
    ($ty:ty, $package:literal, $name:literal) => {
        impl $crate::msg::RosType for $ty {
            const PACKAGE: &'static str = $package;
            const NAME: &'static str = $name;
        }
    };
}
pub(crate) use ros_type;
