//! Trace replay: a header and input records from a host file (or, in lockstep, from
//! QEMU's stdin) through the real control step, one output record per input.

use crate::probe;
use crate::semihost::{HostError, HostFile, Mode};
use crate::stack;
use ndo_smc::{ConfigError, VelocityController};
use ndo_smc_pil_kernel::{
    BuildError, HEADER_BYTES, Header, HeaderError, INPUT_BYTES, Input, Law, OUTPUT_BYTES, Visit,
    Window, WireScalar, build,
};

/// Records per semihosting read in file replay: large enough that the per-call cost
/// of semihosting (a trap into QEMU) is amortised, small enough for the microbit's
/// 16 KiB of RAM (32 × (40 + 72) bytes = 3.5 KiB of buffers).
const CHUNK: usize = 32;

/// Why a replay stopped.
#[derive(Clone, Copy, Debug)]
pub enum ReplayError {
    /// A semihosting call failed.
    Host(HostError),
    /// The header is malformed.
    Header(HeaderError),
    /// The core rejected the configuration the header carries.
    Config(ConfigError),
    /// The header asks for a law this image leaves out.
    NotBuilt,
    /// The input's length after the header is not a whole number of records.
    PartialRecord,
}

impl ReplayError {
    /// A short description for the console; for [`ReplayError::Config`] the
    /// offending field's name follows separately (see [`ReplayError::field`]).
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Host(e) => e.as_str(),
            Self::Header(e) => e.as_str(),
            Self::Config(ConfigError::NonFinite(_)) => "config: not finite",
            Self::Config(ConfigError::NonPositive(_)) => "config: must be greater than zero",
            Self::Config(ConfigError::Negative(_)) => "config: must not be negative",
            Self::Config(ConfigError::InvertedLimits(_)) => {
                "config: torque_min not below torque_max"
            }
            Self::Config(ConfigError::Unstable(_)) => "config: observer unstable at this period",
            Self::Config(ConfigError::Unrepresentable(_)) => {
                "config: out of range or below the scalar's resolution"
            }
            Self::Config(ConfigError::Singular(_)) => "config: singular matrix",
            Self::NotBuilt => "header asks for a law this image was built without",
            Self::PartialRecord => "input length is not a multiple of the record size",
        }
    }

    /// The configuration field the core rejected, if that is the error.
    pub fn field(self) -> Option<&'static str> {
        match self {
            Self::Config(e) => Some(e.field().name()),
            _ => None,
        }
    }
}

impl From<HostError> for ReplayError {
    fn from(e: HostError) -> Self {
        Self::Host(e)
    }
}

/// Brackets the measured part of each step with the instruction-count markers.
struct Markers;

impl Window for Markers {
    fn measure<T, U>(&mut self, input: T, f: impl FnOnce(T) -> U) -> U {
        probe::measure(input, f)
    }
}

/// The replay loop, monomorphised per law by [`build`].
struct Replay {
    src: HostFile,
    dst: HostFile,
    /// Records per read: [`CHUNK`] from a file; 1 in lockstep, where the host sends
    /// the next input only after it has read this output.
    chunk: usize,
}

/// Records replayed, and the stack the replay loop used below its own frame \[bytes\]
/// (`None`: more than the painted window).
pub type Replayed = (usize, Option<u32>);

impl Visit for Replay {
    type Out = Result<Replayed, ReplayError>;

    fn visit<S: WireScalar, C: VelocityController<S>>(mut self, mut law: Law<S, C>) -> Self::Out {
        let mut inbuf = [0u8; CHUNK * INPUT_BYTES];
        let mut outbuf = [0u8; CHUNK * OUTPUT_BYTES];
        let want = self.chunk.clamp(1, CHUNK) * INPUT_BYTES;
        let mut total = 0;
        let painted = stack::paint();
        loop {
            let buf = inbuf.get_mut(..want).unwrap_or_default();
            let got = self.src.read(buf)?;
            let (records, rest) = buf
                .get(..got)
                .unwrap_or_default()
                .as_chunks::<INPUT_BYTES>();
            if !rest.is_empty() {
                return Err(ReplayError::PartialRecord);
            }
            let (outs, _) = outbuf.as_chunks_mut::<OUTPUT_BYTES>();
            for (bytes, out) in records.iter().zip(outs.iter_mut()) {
                *out = step(&mut law, bytes);
            }
            let n = records.len();
            self.dst
                .write_all(outbuf.get(..n * OUTPUT_BYTES).unwrap_or_default())?;
            total += n;
            if got < want {
                return Ok((total, stack::used(painted)));
            }
        }
    }
}

/// One step, out of line: its frame then lies below the stack pointer the replay loop
/// painted from, so the stack measurement sees it (inlined, it would sit in the
/// loop's own frame). The probe window inside `Law::step` is unchanged.
#[inline(never)]
fn step<S: WireScalar, C: VelocityController<S>>(
    law: &mut Law<S, C>,
    bytes: &[u8; INPUT_BYTES],
) -> [u8; OUTPUT_BYTES] {
    law.step(&Input::from_bytes(bytes), &mut Markers).to_bytes()
}

/// Reads the header from `src`, builds its law and replays every record into `dst`;
/// returns the number of records processed.
fn replay(mut src: HostFile, dst: HostFile, chunk: usize) -> Result<Replayed, ReplayError> {
    let mut head = [0u8; HEADER_BYTES];
    let got = src.read(&mut head)?;
    let header =
        Header::from_bytes(head.get(..got).unwrap_or_default()).map_err(ReplayError::Header)?;
    build(&header, Replay { src, dst, chunk }).map_err(|e| match e {
        BuildError::Config(c) => ReplayError::Config(c),
        BuildError::NotBuilt(_) => ReplayError::NotBuilt,
    })?
}

/// File replay: `input` (header + records) into `output`.
pub fn run(input: &str, output: &str) -> Result<Replayed, ReplayError> {
    let src = HostFile::open(input, Mode::ReadBinary)?;
    let dst = HostFile::open(output, Mode::WriteBinary)?;
    replay(src, dst, CHUNK)
}

/// Lockstep: header and then one input record at a time from QEMU's stdin, each
/// output record to QEMU's stdout as soon as it is computed, until the host closes
/// stdin. (`:tt` opened for reading is the host's stdin, for writing its stdout.)
pub fn lockstep() -> Result<Replayed, ReplayError> {
    let src = HostFile::open(":tt", Mode::ReadBinary)?;
    let dst = HostFile::open(":tt", Mode::WriteBinary)?;
    replay(src, dst, 1)
}
