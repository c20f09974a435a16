//! `ndo-smc-ros`: a ROS 2 node for the ndo-smc wheel driver, on a pure-Rust ROS 2 client
//! (`ros2-client` on RustDDS), so it builds and runs without a ROS installation.
//!
//! Read bottom up: the messages ([`msg`]), the node's parts (parameters, limits,
//! odometry, latency), the published messages, DDS and the backends, [`node`], [`cli`],
//! [`app`]. A module imports only from the layers below it; the layer table is in
//! `docs/design.md` ("Layers"), which the xtask test `the_ros_node_keeps_to_its_layers`
//! reads and checks the sources against.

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
