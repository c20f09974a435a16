//! Safe wrappers over the semihosting calls the PIL image needs: the command line,
//! whole-file binary I/O on the host, console text, and exit.
//!
//! Every wrapper passes only pointers to live buffers with their true lengths, which
//! is all the semihosting ABI requires; errors come back as [`HostError`] values.

use cortex_m_semihosting::{debug, hio, nr, syscall1};

/// A semihosting call that failed, naming what was being done.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HostError {
    /// SYS_GET_CMDLINE failed or the line does not fit the buffer.
    Cmdline,
    /// SYS_OPEN failed (missing file, bad path, path too long).
    Open,
    /// SYS_READ failed.
    Read,
    /// SYS_WRITE wrote less than asked.
    Write,
}

impl HostError {
    /// A short description for the console.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Cmdline => "cannot read the semihosting command line",
            Self::Open => "cannot open a host file",
            Self::Read => "cannot read a host file",
            Self::Write => "cannot write a host file",
        }
    }
}

/// Reads the command line QEMU passes to the program (`-semihosting-config
/// arg=…` or `-kernel`/`-append`): the image path, then the arguments, separated
/// by spaces. Returns the part of `buf` that holds it.
pub fn cmdline(buf: &mut [u8]) -> Result<&str, HostError> {
    let mut block = [buf.as_mut_ptr() as usize, buf.len()];
    // SAFETY: the block points at `buf` with its length; the host writes at most
    // that many bytes (including the NUL) and stores the used length in block[1].
    let status = unsafe { syscall1(nr::GET_CMDLINE, block.as_mut_ptr() as usize) };
    let [_, len] = block;
    if status != 0 {
        return Err(HostError::Cmdline);
    }
    let line = buf.get(..len).ok_or(HostError::Cmdline)?;
    core::str::from_utf8(line).map_err(|_| HostError::Cmdline)
}

/// Open modes of SYS_OPEN (ISO C `fopen` modes).
#[derive(Clone, Copy)]
pub enum Mode {
    /// "rb": read an existing binary file.
    ReadBinary,
    /// "wb": create or truncate a binary file for writing.
    WriteBinary,
}

/// A file on the host, closed on drop.
pub struct HostFile {
    handle: usize,
}

/// Longest host path accepted, in bytes (without the terminating NUL).
pub const MAX_PATH: usize = 255;

impl HostFile {
    /// Opens `path` on the host.
    pub fn open(path: &str, mode: Mode) -> Result<Self, HostError> {
        // SYS_OPEN wants a NUL-terminated name plus its length without the NUL.
        let mut name = [0u8; MAX_PATH + 1];
        let bytes = path.as_bytes();
        name.get_mut(..bytes.len())
            .ok_or(HostError::Open)?
            .copy_from_slice(bytes);
        let mode = match mode {
            Mode::ReadBinary => nr::open::R_BINARY,
            Mode::WriteBinary => nr::open::W_TRUNC_BINARY,
        };
        let block = [name.as_ptr() as usize, mode, bytes.len()];
        // SAFETY: the block holds a pointer to a NUL-terminated name that outlives
        // the call, a valid mode and the name's length.
        let handle = unsafe { syscall1(nr::OPEN, block.as_ptr() as usize) };
        if handle as isize == -1 {
            Err(HostError::Open)
        } else {
            Ok(Self { handle })
        }
    }

    /// Reads until `buf` is full or the file ends; returns the bytes read.
    pub fn read(&mut self, buf: &mut [u8]) -> Result<usize, HostError> {
        let mut filled = 0;
        while let Some(rest) = buf.get_mut(filled..) {
            if rest.is_empty() {
                break;
            }
            let block = [self.handle, rest.as_mut_ptr() as usize, rest.len()];
            // SAFETY: the block points at the unfilled tail of `buf` with its
            // length; the host writes at most that many bytes.
            let not_read = unsafe { syscall1(nr::READ, block.as_ptr() as usize) };
            if not_read > rest.len() {
                return Err(HostError::Read);
            }
            let got = rest.len() - not_read;
            if got == 0 {
                break; // end of file
            }
            filled += got;
        }
        Ok(filled)
    }

    /// Writes all of `bytes`.
    pub fn write_all(&mut self, bytes: &[u8]) -> Result<(), HostError> {
        let block = [self.handle, bytes.as_ptr() as usize, bytes.len()];
        // SAFETY: the block points at `bytes` with its length; the host only reads.
        let not_written = unsafe { syscall1(nr::WRITE, block.as_ptr() as usize) };
        if not_written == 0 {
            Ok(())
        } else {
            Err(HostError::Write)
        }
    }
}

impl Drop for HostFile {
    fn drop(&mut self) {
        // SAFETY: closes a handle this value owns; it is not used afterwards.
        unsafe { syscall1(nr::CLOSE, &raw const self.handle as usize) };
    }
}

/// The host console (QEMU's stderr, so that stdout stays free for lockstep records),
/// as a `ufmt` writer: `ufmt` rather than
/// `core::fmt`, because its formatting has no panicking branches, which the
/// `panic-never` link check requires.
pub struct Console(Option<hio::HostStream>);

impl Console {
    /// Opens the console; writes are dropped if the host has none.
    pub fn open() -> Self {
        Self(hio::hstderr().ok())
    }
}

impl ufmt::uWrite for Console {
    type Error = core::convert::Infallible;

    fn write_str(&mut self, s: &str) -> Result<(), Self::Error> {
        if let Some(stream) = self.0.as_mut() {
            // Nothing sensible to do if the console itself fails.
            let _ = stream.write_all(s.as_bytes());
        }
        Ok(())
    }
}

/// Ends the QEMU run: exit status 0 for `true`, 1 for `false`.
pub fn exit(success: bool) -> ! {
    debug::exit(if success {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    // Only reached if a debugger resumes the program after the exit request.
    loop {
        cortex_m::asm::bkpt();
    }
}
