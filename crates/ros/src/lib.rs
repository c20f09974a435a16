//! `ndo-smc-ros`: a ROS 2 node for the ndo-smc wheel driver, on a pure-Rust ROS 2 client
//! (`ros2-client` on RustDDS), so it builds and runs without a ROS installation.
//!
//! Layers, bottom up (each module imports only from the layers above its own;
//! `cargo test -p xtask` checks it, `the_ros_node_keeps_to_its_layers`):
//!
//! | layer | modules | what |
//! |---|---|---|
//! | 0 | `msg` | the ROS 2 messages as serde structures |
//! | 0 | `params`, `limits`, `odometry`, `latency` | parameters, the command limits and timeout, dead reckoning, the latency record |
//! | 1 | `messages` | the published messages from the node's state |
//! | 1 | `dds`, `topics` | the participant from ROS 2's environment, the topics and their QoS |
//! | 1 | `backend` | serial, TCP or the simulated board behind the board's client |
//! | 2 | `node` | the loop |
//! | 4 | `cli` | the command line |
//! | 5 | `app` | `main`'s body |

pub mod msg;

pub mod latency;
pub mod limits;
pub mod odometry;
pub mod params;

pub mod backend;
pub mod dds;
pub mod messages;
pub mod topics;

pub mod node;

pub mod app;
pub mod cli;
