//! `sim` and `emulate`: a board for other hosts to connect to, simulated or emulated.

use ndo_smc_host::{HostError, emulator, sim};

/// `sim`: the simulated board on a TCP port, one connection after another.
pub fn serve_sim(listen: &str) -> Result<(), HostError> {
    let listener = std::net::TcpListener::bind(listen)?;
    eprintln!("simulated board on {listen} (Ctrl-C to stop)");
    // One board for every connection, so settings persist as on a real board (it is
    // paused while no host is connected).
    let mut board = sim::SimBoard::new();
    loop {
        let (mut stream, peer) = listener.accept()?;
        stream.set_nodelay(true)?;
        eprintln!("host connected from {peer}");
        if let Err(e) = board.serve(&mut stream, 1.0, None) {
            eprintln!("connection ended: {e}");
        }
    }
}

/// `emulate`: the board image on QEMU, its UART on a local TCP port.
pub fn emulate(port: u16, image: Option<&std::path::Path>) -> Result<(), HostError> {
    let image = match image {
        Some(i) => i.to_path_buf(),
        None => emulator::build_image(&emulator::repo_root())?,
    };
    // The guest starts at once, as a powered board does before its host connects.
    let mut emu = emulator::Emulator::boot_on(&image, port, false)?;
    eprintln!(
        "board image {} on QEMU netduinoplus2, USART2 on 127.0.0.1:{port} (Ctrl-C to stop)",
        image
            .canonicalize()
            .unwrap_or_else(|_| image.clone())
            .display()
    );
    let status = emu.wait()?;
    Err(HostError::Io(std::io::Error::other(format!(
        "QEMU ended: {status}"
    ))))
}
