//! Stack depths the image measures by painting (`pil/src/stack.rs`) and prints as
//! `ndo-smc-pil: stack <what>: <n> bytes`, checked against `[stack.<board>]` of
//! budget.toml.

use serde::Deserialize;

/// The `[stack.<board>]` table: most bytes of stack below the painting frame.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StackBudget {
    /// The replay loop: one `Law::step` (outer loop + velocity law), out of line, and
    /// the semihosting reads and writes between steps; every controller, reference
    /// and corner-case inputs.
    pub replay_max: u32,
    /// The flood loop: the board's UART task (decoder) and control task (`tick`), out
    /// of line, and the semihosting I/O between periods.
    pub flood_max: u32,
    /// The watchdog run's idle loop with the control interrupt on top of it (exception
    /// frame, SysTick handler: `tick` and the feed; the drive is built before it starts);
    /// mps2-an386 only.
    pub interrupt_max: Option<u32>,
}

/// The depth printed for `what`, from the image's console text.
pub fn parse(console: &str, what: &str) -> Result<u32, String> {
    let prefix = format!("ndo-smc-pil: stack {what}: ");
    let line = console
        .lines()
        .find_map(|l| l.trim().strip_prefix(&prefix))
        .ok_or(format!(
            "the image printed no `stack {what}` line:\n{console}"
        ))?;
    line.strip_suffix(" bytes")
        .and_then(|n| n.parse().ok())
        .ok_or(format!("stack {what} not measured: {line}"))
}

/// Fails if `used` exceeds `max`.
pub fn check(board: impl std::fmt::Display, what: &str, used: u32, max: u32) -> Result<(), String> {
    if used > max {
        return Err(format!(
            "stack on {board}: the {what} used {used} bytes, budget.toml [stack.{board}] allows {max}"
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_images_line_and_rejects_an_unmeasured_one() {
        let text =
            "ndo-smc-pil: x replayed 3 records\nndo-smc-pil: stack replay loop: 1280 bytes\n";
        assert_eq!(parse(text, "replay loop"), Ok(1280));
        assert!(parse(text, "flood loop").is_err());
        let over = "ndo-smc-pil: stack replay loop: more than the 8192-byte painted window";
        assert!(parse(over, "replay loop").is_err());
    }

    #[test]
    fn over_budget_fails() {
        assert!(check("b", "w", 100, 100).is_ok());
        assert!(check("b", "w", 101, 100).is_err());
    }
}
