//! The emulated boards and how QEMU is started for them.

use std::fmt;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A QEMU machine the PIL image runs on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Board {
    /// `mps2-an386`: Cortex-M4F, image built for `thumbv7em-none-eabihf`.
    Mps2An386,
    /// `microbit`: nRF51822, Cortex-M0, image built for `thumbv6m-none-eabi`.
    Microbit,
}

impl Board {
    /// Parses a QEMU machine name.
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "mps2-an386" => Some(Self::Mps2An386),
            "microbit" => Some(Self::Microbit),
            _ => None,
        }
    }

    /// QEMU's name for the machine.
    pub fn machine(self) -> &'static str {
        match self {
            Self::Mps2An386 => "mps2-an386",
            Self::Microbit => "microbit",
        }
    }

    /// Machine and CPU options; the same as the runners in `.cargo/config.toml`.
    fn machine_args(self) -> &'static [&'static str] {
        match self {
            Self::Mps2An386 => &["-machine", "mps2-an386", "-cpu", "cortex-m4"],
            Self::Microbit => &["-machine", "microbit"],
        }
    }
}

impl fmt::Display for Board {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.machine())
    }
}

/// The instruction-counting plugin and the probe markers' addresses.
pub struct Counter {
    /// Path of `libinsncount.so`.
    pub plugin: PathBuf,
    /// Entry address of `pil_probe_begin`.
    pub begin: u64,
    /// Entry address of `pil_probe_end`.
    pub end: u64,
    /// File the plugin writes one count per begin/end pair to.
    pub out: PathBuf,
}

/// What a finished QEMU run left behind.
pub struct Run {
    /// QEMU's exit status (the program's semihosting exit code).
    pub success: bool,
    /// Everything the program printed (semihosting console).
    pub stdout: String,
    /// QEMU's own messages, including the plugin's summary.
    pub stderr: String,
}

/// A problem starting or finishing QEMU.
#[derive(Debug)]
pub enum QemuError {
    /// An argument contains a character QEMU's option syntax or the image's
    /// command-line split cannot carry (`,` or a space).
    BadArgument(String),
    /// QEMU could not be started (not installed?).
    Spawn(std::io::Error),
    /// QEMU was still running after the time limit and was killed.
    Timeout(Duration),
}

impl fmt::Display for QemuError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::BadArgument(a) => write!(
                f,
                "argument `{a}` contains `,` or a space, which the semihosting command line cannot carry"
            ),
            Self::Spawn(e) => write!(
                f,
                "cannot start qemu-system-arm ({e}); install it with `apt-get install -y qemu-system-arm`"
            ),
            Self::Timeout(t) => write!(f, "QEMU did not exit within {} s; killed", t.as_secs()),
        }
    }
}

/// Longest a PIL run may take before it is treated as hung.
pub const TIME_LIMIT: Duration = Duration::from_secs(300);

/// The QEMU command for `image` on `board` with the semihosting command line
/// `image args…`, optionally under the instruction counter.
fn command(
    board: Board,
    image: &Path,
    args: &[&str],
    counter: Option<&Counter>,
    qemu_extra: &[&str],
) -> Result<Command, QemuError> {
    let image_arg = image.display().to_string();
    let mut semihosting = String::from("enable=on,target=native");
    for a in std::iter::once(image_arg.as_str()).chain(args.iter().copied()) {
        if a.contains(',') || a.contains(' ') {
            return Err(QemuError::BadArgument(a.to_owned()));
        }
        semihosting.push_str(",arg=");
        semihosting.push_str(a);
    }
    let mut cmd = Command::new("qemu-system-arm");
    cmd.args(board.machine_args())
        // -icount shift=0: one instruction per virtual nanosecond, so timers and
        // anything time-dependent are deterministic.
        .args(["-nographic", "-monitor", "none", "-serial", "none"])
        .args(["-icount", "shift=0"])
        .args(["-semihosting-config", &semihosting])
        .args(qemu_extra)
        .arg("-kernel")
        .arg(image);
    if let Some(c) = counter {
        let out = c.out.display().to_string();
        if out.contains(',') {
            return Err(QemuError::BadArgument(out));
        }
        // `-d plugin` routes qemu_plugin_outs (the summary line) to stderr.
        cmd.args(["-d", "plugin", "-plugin"]).arg(format!(
            "{},begin={:#x},end={:#x},out={out}",
            c.plugin.display(),
            c.begin,
            c.end
        ));
    }
    Ok(cmd)
}

/// Runs `image` on `board` with the semihosting command line `image args…`,
/// optionally under the instruction counter.
pub fn run(
    board: Board,
    image: &Path,
    args: &[&str],
    counter: Option<&Counter>,
) -> Result<Run, QemuError> {
    run_with(board, image, args, counter, &[])
}

/// [`run`] with further QEMU options (e.g. `-action watchdog=none`).
pub fn run_with(
    board: Board,
    image: &Path,
    args: &[&str],
    counter: Option<&Counter>,
    qemu_extra: &[&str],
) -> Result<Run, QemuError> {
    let mut child = command(board, image, args, counter, qemu_extra)?
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(QemuError::Spawn)?;
    // Drain both pipes on threads so a chatty program cannot block on a full pipe.
    let stdout = child.stdout.take().map(drain);
    let stderr = child.stderr.take().map(drain);
    let started = Instant::now();
    let status = loop {
        match child.try_wait().map_err(QemuError::Spawn)? {
            Some(status) => break status,
            None if started.elapsed() > TIME_LIMIT => {
                let _ = child.kill();
                let _ = child.wait();
                return Err(QemuError::Timeout(TIME_LIMIT));
            }
            None => std::thread::sleep(Duration::from_millis(5)),
        }
    };
    let join = |h: Option<std::thread::JoinHandle<String>>| {
        h.and_then(|h| h.join().ok()).unwrap_or_default()
    };
    Ok(Run {
        success: status.success(),
        stdout: join(stdout),
        stderr: join(stderr),
    })
}

/// Starts `image` on `board` with stdin and stdout piped (the lockstep channel; the
/// image's `:tt` is QEMU's stdin/stdout) and stderr drained on a thread.
pub fn spawn_piped(
    board: Board,
    image: &Path,
    args: &[&str],
) -> Result<(std::process::Child, std::thread::JoinHandle<String>), QemuError> {
    let mut child = command(board, image, args, None, &[])?
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(QemuError::Spawn)?;
    let stderr = child
        .stderr
        .take()
        .map(drain)
        .unwrap_or_else(|| std::thread::spawn(String::new));
    Ok((child, stderr))
}

fn drain(mut pipe: impl std::io::Read + Send + 'static) -> std::thread::JoinHandle<String> {
    std::thread::spawn(move || {
        let mut bytes = Vec::new();
        let _ = pipe.read_to_end(&mut bytes);
        String::from_utf8_lossy(&bytes).into_owned()
    })
}
