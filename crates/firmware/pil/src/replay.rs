//! Trace replay: input records from a host file through the step to an output file.

use crate::probe::measure;
use crate::semihost::{HostError, HostFile, Mode};
use ndo_smc_pil_kernel::{INPUT_BYTES, Input, OUTPUT_BYTES, Output, placeholder_step};

/// Records per semihosting read: large enough that the per-call cost of
/// semihosting (a trap into QEMU) is amortised, small enough for the microbit's
/// 16 KiB of RAM.
const CHUNK: usize = 64;

/// Why a replay stopped.
#[derive(Clone, Copy, Debug)]
pub enum ReplayError {
    /// A semihosting call failed.
    Host(HostError),
    /// The input file's length is not a whole number of records.
    PartialRecord,
}

impl ReplayError {
    /// A short description for the console.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Host(e) => e.as_str(),
            Self::PartialRecord => "input length is not a multiple of the record size",
        }
    }
}

impl From<HostError> for ReplayError {
    fn from(e: HostError) -> Self {
        Self::Host(e)
    }
}

/// Replays `input` into `output`; returns the number of records processed.
pub fn run(input: &str, output: &str) -> Result<usize, ReplayError> {
    let mut src = HostFile::open(input, Mode::ReadBinary)?;
    let mut dst = HostFile::open(output, Mode::WriteBinary)?;
    let mut inbuf = [0u8; CHUNK * INPUT_BYTES];
    let mut outbuf = [0u8; CHUNK * OUTPUT_BYTES];
    let mut total = 0;
    loop {
        let got = src.read(&mut inbuf)?;
        let (records, rest) = inbuf
            .get(..got)
            .unwrap_or_default()
            .as_chunks::<INPUT_BYTES>();
        if !rest.is_empty() {
            return Err(ReplayError::PartialRecord);
        }
        let (outs, _) = outbuf.as_chunks_mut::<OUTPUT_BYTES>();
        for (bytes, out) in records.iter().zip(outs.iter_mut()) {
            *out = measure(Input::from_bytes(bytes), placeholder_step).to_bytes();
        }
        let n = records.len();
        dst.write_all(outbuf.get(..n * OUTPUT_BYTES).unwrap_or_default())?;
        total += n;
        if got < inbuf.len() {
            return Ok(total);
        }
    }
}

/// Checks the step on the target against values derived by hand (see the kernel's
/// unit tests); catches a broken FPU set-up or soft-float path before any replay.
pub fn self_test() -> bool {
    // 2·3 + 1 = 7 → clamped to 3; sin(0)·e^0 = 0.
    let Output([y0, y1]) = placeholder_step(Input([2.0, 3.0, 1.0, 0.0]));
    // 0.5·(−2) + 0.25 = −0.75, exact in binary.
    let Output([z0, _]) = placeholder_step(Input([0.5, -2.0, 0.25, 0.0]));
    y0 == 3.0 && y1 == 0.0 && z0 == -0.75
}
