//! Progress bars for steps that take over a second, hidden when stderr is not a terminal.

pub use indicatif::ProgressBar;
use indicatif::ProgressStyle;
use std::io::IsTerminal;

/// A bar of `len` steps labelled `msg`, with elapsed time and ETA; hidden (draws nothing)
/// unless stderr is a TTY, so logs and CI output stay clean.
pub fn bar(len: u64, msg: &'static str) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::new(len).with_message(msg);
    // The template is a constant, so this cannot fail; fall back to the default style anyway.
    if let Ok(style) =
        ProgressStyle::with_template("{msg:>12} [{bar:40}] {pos}/{len} {elapsed} (ETA {eta})")
    {
        pb.set_style(style.progress_chars("=> "));
    }
    pb
}

/// A spinner with elapsed time labelled `msg`, for a step whose progress cannot be
/// counted; hidden unless stderr is a TTY.
pub fn spinner(msg: &'static str) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::new_spinner().with_message(msg);
    if let Ok(style) = ProgressStyle::with_template("{msg:>12} {spinner} {elapsed}") {
        pb.set_style(style);
    }
    pb.enable_steady_tick(std::time::Duration::from_millis(100));
    pb
}

/// Advances `bar` by one when dropped: a step counts as done however it ends (an early
/// `?` return included).
pub struct IncOnDrop<'a>(pub &'a ProgressBar);

impl Drop for IncOnDrop<'_> {
    fn drop(&mut self) {
        self.0.inc(1);
    }
}
