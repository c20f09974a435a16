//! Byte pipes to the board.

use std::io::{self, Read, Write};
use std::net::{TcpStream, ToSocketAddrs};
use std::time::Duration;

use crate::HostError;

/// A full-duplex byte stream to the board.
pub trait Transport {
    /// Writes every byte.
    ///
    /// # Errors
    /// The transport's I/O error.
    fn send(&mut self, bytes: &[u8]) -> io::Result<()>;

    /// Reads what has arrived, waiting at most `timeout` (zero: not at all); `Ok(0)` if
    /// nothing came.
    ///
    /// # Errors
    /// The transport's I/O error (a closed connection is `UnexpectedEof`).
    fn receive(&mut self, buf: &mut [u8], timeout: Duration) -> io::Result<usize>;
}

impl<T: Transport + ?Sized> Transport for Box<T> {
    fn send(&mut self, bytes: &[u8]) -> io::Result<()> {
        (**self).send(bytes)
    }

    fn receive(&mut self, buf: &mut [u8], timeout: Duration) -> io::Result<usize> {
        (**self).receive(buf, timeout)
    }
}

/// A serial port (USB-serial adapter on the board's USART2).
pub struct SerialTransport {
    port: Box<dyn serialport::SerialPort>,
}

impl SerialTransport {
    /// Opens `path` at `baud` [bit/s], 8N1.
    ///
    /// # Errors
    /// [`HostError::Port`] naming the port and the ports that exist.
    pub fn open(path: &str, baud: u32) -> Result<Self, HostError> {
        serialport::new(path, baud)
            .timeout(Duration::from_millis(10))
            .open()
            .map(|port| Self { port })
            .map_err(|e| HostError::Port {
                port: path.to_owned(),
                reason: e.to_string(),
                available: {
                    let ports = list_ports();
                    if ports.is_empty() {
                        "none".to_owned()
                    } else {
                        ports.join(", ")
                    }
                },
            })
    }
}

impl Transport for SerialTransport {
    fn send(&mut self, bytes: &[u8]) -> io::Result<()> {
        self.port.write_all(bytes)?;
        self.port.flush()
    }

    fn receive(&mut self, buf: &mut [u8], timeout: Duration) -> io::Result<usize> {
        // A zero timeout polls without waiting (serialport polls the descriptor with it).
        self.port.set_timeout(timeout).map_err(io::Error::other)?;
        match self.port.read(buf) {
            Ok(n) => Ok(n),
            Err(e) if e.kind() == io::ErrorKind::TimedOut => Ok(0),
            Err(e) => Err(e),
        }
    }
}

/// The serial ports the system reports (names only).
pub fn list_ports() -> Vec<String> {
    serialport::available_ports()
        .map(|ports| ports.into_iter().map(|p| p.port_name).collect())
        .unwrap_or_default()
}

/// A TCP connection: QEMU's `-serial tcp:…,server` or the simulated board.
pub struct TcpTransport {
    stream: TcpStream,
}

impl TcpTransport {
    /// Connects to `address` (e.g. `127.0.0.1:4000`).
    ///
    /// # Errors
    /// [`HostError::Port`] if nothing listens there.
    pub fn connect(address: &str) -> Result<Self, HostError> {
        let failed = |reason: String| HostError::Port {
            port: format!("tcp:{address}"),
            reason,
            available: "not applicable; for TCP start the emulator or `ndo-smc-ctl sim` first"
                .to_owned(),
        };
        let addr = address
            .to_socket_addrs()
            .map_err(|e| failed(e.to_string()))?
            .next()
            .ok_or_else(|| failed("no address".to_owned()))?;
        let stream = TcpStream::connect_timeout(&addr, Duration::from_secs(2))
            .map_err(|e| failed(e.to_string()))?;
        stream
            .set_nodelay(true)
            .map_err(|e| failed(e.to_string()))?;
        Ok(Self { stream })
    }

    /// Wraps a connected stream.
    pub fn from_stream(stream: TcpStream) -> Self {
        Self { stream }
    }
}

impl Transport for TcpTransport {
    fn send(&mut self, bytes: &[u8]) -> io::Result<()> {
        self.stream.write_all(bytes)
    }

    fn receive(&mut self, buf: &mut [u8], timeout: Duration) -> io::Result<usize> {
        // A socket timeout cannot be zero, and a short one is rounded up to the kernel's
        // tick (4 ms at 250 Hz): a zero timeout reads without blocking instead.
        let read = if timeout.is_zero() {
            self.stream.set_nonblocking(true)?;
            let r = self.stream.read(buf);
            self.stream.set_nonblocking(false)?;
            r
        } else {
            self.stream.set_read_timeout(Some(timeout))?;
            self.stream.read(buf)
        };
        match read {
            Ok(0) => Err(io::Error::new(
                io::ErrorKind::UnexpectedEof,
                "the board closed the connection",
            )),
            Ok(n) => Ok(n),
            Err(e)
                if matches!(
                    e.kind(),
                    io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut
                ) =>
            {
                Ok(0)
            }
            Err(e) => Err(e),
        }
    }
}
