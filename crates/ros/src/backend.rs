//! The three backends behind one interface: the board's client over a serial port,
//! over TCP (the emulated board on QEMU) or over an in-process pipe to the simulated
//! board (the firmware's service on the plant crate's robot, in real time).

use std::path::Path;
use std::thread;
use std::time::Duration;

use ndo_smc_host::protocol::{Identity, MotorWire, ParamGroup, Params, RobotWire, TelemetryWire};
use ndo_smc_host::sim::{SimBoard, SimWorld};
use ndo_smc_host::{
    Client, ClientOptions, HostError, SerialTransport, TcpTransport, Transport, pipe,
};
use ndo_smc_sil::export::board::BoardParams;
use ndo_smc_sil::scenario::Scenario;

/// A byte pipe to some board.
pub type Link = Box<dyn Transport + Send>;

/// Why the backend did not start.
#[derive(Debug, thiserror::Error)]
pub enum BackendError {
    /// The link or the board.
    #[error(transparent)]
    Host(#[from] HostError),
    /// The scenario file.
    #[error("--scenario: {0}")]
    Scenario(String),
    /// A scenario that lists no preset, and no `--preset`.
    #[error("--scenario: the scenario lists no presets; name one with --preset")]
    NoPreset,
    /// An unknown preset.
    #[error(
        "--preset {0}: no [robots.{0}] table in the scenario and no built-in preset of that name"
    )]
    Preset(String),
}

/// Which board.
#[derive(Clone, Debug)]
pub enum Target {
    /// A serial port, e.g. `/dev/ttyUSB0`, at `baud`.
    Serial {
        /// The port.
        port: String,
        /// Line rate [bit/s].
        baud: u32,
    },
    /// `HOST:PORT` (the emulated board, or `ndo-smc-ctl sim`).
    Tcp(String),
    /// The simulated board on a scenario's preset.
    Sim {
        /// The scenario file.
        scenario: std::path::PathBuf,
        /// `[robots.NAME]` or a built-in preset; `None`: the scenario's first robot.
        preset: Option<String>,
    },
}

/// A connected board.
pub struct Board {
    /// The client.
    pub client: Client<Link>,
    /// Who it is.
    pub identity: Identity,
}

/// Connects to `target`. For `Sim`, starts the simulated board on its own thread with
/// the scenario's terrain and true robot, and loads the preset's board parameters
/// (robot and `[smc_ndo]` gains, as `ndo-smc-sil board-params` writes them) over the
/// link, as `ndo-smc-ctl load` would.
///
/// # Errors
/// [`BackendError`]: the port, the scenario, the preset, the board's answers.
pub fn connect(target: &Target) -> Result<Board, BackendError> {
    // Every telemetry sample is kept for the node: the wheel-angle unwrap needs each one.
    let options = ClientOptions {
        record: true,
        ..ClientOptions::default()
    };
    let (link, sim): (Link, Option<BoardParams>) = match target {
        Target::Serial { port, baud } => (Box::new(SerialTransport::open(port, *baud)?), None),
        Target::Tcp(address) => (Box::new(TcpTransport::connect(address)?), None),
        Target::Sim { scenario, preset } => {
            let (world, params) = sim_world(scenario, preset.as_deref())?;
            let (host, mut board_end) = pipe::pair();
            thread::Builder::new()
                .name("simulated-board".to_owned())
                .spawn(move || {
                    let mut board = SimBoard::on(world);
                    // Ends when the node drops its end of the pipe.
                    let _ = board.serve(&mut board_end, 1.0, None);
                })
                .map_err(HostError::Io)?;
            (Box::new(host), Some(params))
        }
    };
    let (mut client, identity) = Client::connect(link, options)?;
    if let Some(p) = sim {
        client.set(Params::Robot(p.robot))?;
        client.set(Params::Gains(p.gains))?;
        client.set(Params::Observer(p.observer))?;
    }
    Ok(Board { client, identity })
}

fn sim_world(file: &Path, preset: Option<&str>) -> Result<(SimWorld, BoardParams), BackendError> {
    let scenario = Scenario::from_file(file).map_err(|e| BackendError::Scenario(e.to_string()))?;
    let name = match preset {
        Some(p) => p.to_owned(),
        None => scenario
            .presets
            .first()
            .cloned()
            .ok_or(BackendError::NoPreset)?,
    };
    let plant = scenario
        .plant_config(&name)
        .ok_or_else(|| BackendError::Preset(name.clone()))?;
    let params = BoardParams::of(&scenario, &name).map_err(|_| BackendError::Preset(name))?;
    let world = SimWorld {
        terrain: plant.terrain,
        seed: plant.seed,
        robot: Some(plant.robot),
    };
    Ok((world, params))
}

/// What the node needs of the board's parameters.
#[derive(Clone, Copy, Debug)]
pub struct BoardGeometry {
    /// The robot.
    pub robot: RobotWire,
    /// The motor (its gear ratio scales the encoders).
    pub motor: MotorWire,
    /// Encoder counts per wheel revolution, after quadrature decoding.
    pub counts_per_rev: u32,
    /// Encoder direction per wheel `[right, left]`.
    pub encoder_invert: [bool; 2],
    /// Telemetry rate \[Hz\].
    pub telemetry_hz: u16,
}

/// Reads the robot, motor, encoder and telemetry groups.
///
/// # Errors
/// The board's answers.
pub fn geometry(client: &mut Client<Link>) -> Result<BoardGeometry, HostError> {
    let Params::Robot(robot) = client.get(ParamGroup::Robot)? else {
        return Err(unexpected("robot"));
    };
    let Params::Motor(motor) = client.get(ParamGroup::Motor)? else {
        return Err(unexpected("motor"));
    };
    let Params::Encoder(encoder) = client.get(ParamGroup::Encoder)? else {
        return Err(unexpected("encoder"));
    };
    let Params::Telemetry(TelemetryWire { rate_hz }) = client.get(ParamGroup::Telemetry)? else {
        return Err(unexpected("telemetry"));
    };
    Ok(BoardGeometry {
        robot,
        motor,
        counts_per_rev: encoder.counts_per_rev,
        encoder_invert: encoder.invert,
        telemetry_hz: rate_hz,
    })
}

fn unexpected(group: &str) -> HostError {
    HostError::Unexpected {
        what: format!("get {group}"),
        answer: "another parameter group".to_owned(),
    }
}

/// Sets the board's telemetry rate \[Hz\] (0: keeps it).
///
/// # Errors
/// The board's answer (a rate it does not take is rejected by name).
pub fn set_telemetry_rate(client: &mut Client<Link>, rate_hz: u16) -> Result<(), HostError> {
    if rate_hz == 0 {
        return Ok(());
    }
    client.set(Params::Telemetry(TelemetryWire { rate_hz }))?;
    // Let the line settle on the new rate.
    thread::sleep(Duration::from_millis(20));
    Ok(())
}
