//! `Reboot` and `FactoryReset` on the emulated board.

use std::thread;
use std::time::Duration;

use ndo_smc_host::protocol::ParamsSource;
use ndo_smc_host::{Client, ClientOptions, HostError, TcpTransport};

use super::{Outcome, telemetry};

/// `Reboot` and `FactoryReset`: refused while the drive runs; otherwise answered, and the
/// board starts again (its clock from zero, a new session needed; the emulated store is
/// RAM, so both start on the defaults).
pub fn restarts(transport: TcpTransport, o: &mut Outcome) -> Result<(), HostError> {
    let (mut c, _) = Client::connect(transport, ClientOptions::default())?;
    c.arm()?;
    let refused = c.reboot();
    o.check(
        matches!(refused, Err(HostError::Rejected { .. })),
        "reboot refused while the drive runs",
        format!("{refused:?}"),
    );
    c.disarm()?;
    let before = telemetry(&mut c)?.t_us;
    for (what, factory) in [("reboot", false), ("factory reset", true)] {
        if factory {
            c.factory_reset()?;
        } else {
            c.reboot()?;
        }
        thread::sleep(Duration::from_millis(300));
        let id = c.identify()?;
        let t = telemetry(&mut c)?;
        o.check(
            t.t_us < before && t.t_us < 2_000_000 && id.params == ParamsSource::DefaultsBlank,
            &format!("{what}: answered, the board starts again on the defaults"),
            format!(
                "board clock {:.3} s after the restart (before: {:.3} s), {:?}, {:?}",
                f64::from(t.t_us) * 1e-6,
                f64::from(before) * 1e-6,
                t.state,
                id.params
            ),
        );
    }
    Ok(())
}
