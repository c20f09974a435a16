//! What `info` and the warnings before a command print of the board's state.

use std::time::Duration;

use ndo_smc_host::protocol::{
    DriveState, FaultFlags, Identity, LATCHING_MASK, LinkCounters, ParamsSource,
};
use ndo_smc_host::trace::{fault_names, state_name};
use ndo_smc_host::{Client, HostError, Transport};

/// What the board is doing as this host connects (it may be one left faulted or stopped
/// by an earlier run): printed by `info`, and a warning before `arm`, `drive` and `play`
/// when it is not simply disarmed. Waits for up to three telemetry periods.
pub fn report_state<T: Transport>(
    client: &mut Client<T>,
    identity: &Identity,
    always: bool,
) -> Result<(), HostError> {
    if identity.telemetry_hz == 0 {
        return Ok(());
    }
    let wait = Duration::from_secs_f64(3.0 / f64::from(identity.telemetry_hz))
        .max(Duration::from_millis(100));
    let Ok(t) = client.next_telemetry(wait) else {
        return Ok(());
    };
    let latched = t.faults.0 & LATCHING_MASK;
    let state = format!(
        "{}{}",
        state_name(t.state),
        if latched == 0 {
            String::new()
        } else {
            format!(", faults {}", fault_names(FaultFlags(latched)))
        }
    );
    if always {
        println!("state      {state}");
        println!("link       {}", link_counters(&t.link));
    } else if t.state != DriveState::Disarmed || latched != 0 {
        eprintln!("ndo-smc-ctl: the board is {state} (from before this connection)");
    }
    Ok(())
}

/// The board's link counters in one line: frames and requests, then the UART's errors
/// and the receive DMA's laps.
pub fn link_counters(c: &LinkCounters) -> String {
    format!(
        "accepted {}, dropped {}, refused {}, queue full {}, telemetry dropped {}; \
         UART overrun {}, framing {}, noise {}, DMA laps {}",
        c.accepted,
        c.dropped,
        c.refused,
        c.queue_full,
        c.telemetry_dropped,
        c.uart_overrun,
        c.uart_framing,
        c.uart_noise,
        c.dma_laps
    )
}

/// The board's identity, one item a line, as `info` prints it.
pub fn print_identity(id: &Identity) {
    println!("board      {}", id.board);
    println!("firmware   {}", id.firmware);
    println!("protocol   {}", id.protocol);
    println!("control    {} Hz", id.control_hz);
    println!("telemetry  {} Hz", id.telemetry_hz);
    let source = match id.params {
        ParamsSource::Stored { generation } => format!("stored (generation {generation})"),
        ParamsSource::DefaultsBlank => "defaults (store blank)".to_owned(),
        ParamsSource::DefaultsCorrupt => "defaults (store corrupt)".to_owned(),
        ParamsSource::DefaultsInvalid => "defaults (stored parameters rejected)".to_owned(),
    };
    println!("parameters {source}");
    let faults = fault_names(id.faults);
    println!(
        "start-up   {}",
        if faults.is_empty() { "ok" } else { &faults }
    );
}
