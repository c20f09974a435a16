//! Host side of the ndo-smc wheel-driver link.
//!
//! [`Client`] speaks the board's two-way protocol (`ndo_smc_protocol::link`) over any
//! [`Transport`]: a serial port ([`SerialTransport`]), TCP ([`TcpTransport`], for the
//! emulated board and tests) or an in-process pipe ([`pipe`]). Its
//! [`read`](Client::read) / [`write`](Client::write) pair is what a fixed-rate control
//! loop (a ROS 2 `ros2_control` hardware interface, say) calls once per cycle; the other
//! methods are the acknowledged requests. [`sim`] is a simulated board running the
//! firmware's own service on the plant crate's robot, for trying the tool without
//! hardware. [`angles`] accumulates the wheel angles from the telemetry's 16-bit counters;
//! [`faults`] turns the board's fault register into text; [`commission`] finds each
//! wheel's polarity with a bounded open-loop test before the first `Arm`.

pub mod angles;
mod client;
pub mod commission;
pub mod emulator;
mod error;
pub mod faults;
pub mod kinematics;
pub mod load;
pub mod pipe;
pub mod profile;
pub mod scenario;
pub mod sim;
pub mod trace;
mod transport;

pub use client::{Client, ClientOptions, Sample};
pub use error::HostError;
pub use transport::{
    PortInfo, SerialTransport, TcpTransport, Transport, list_ports, port_details, resolve_port,
};

pub use ndo_smc_protocol::link as protocol;
