//! A board of another protocol version is named, not misread, and a silent one times out.

// Tests unwrap and panic freely: a panic is a test failure.
#![allow(clippy::unwrap_used, clippy::panic, clippy::indexing_slicing)]

use std::thread;
use std::time::Duration;

use ndo_smc_host::pipe::pair;
use ndo_smc_host::protocol::PROTOCOL_VERSION;
use ndo_smc_host::{Client, ClientOptions, HostError, Transport};
use ndo_smc_protocol::CRC;

/// COBS by the definition (no zero bytes; each code byte gives the distance to the
/// next zero), with the delimiter.
fn cobs_frame(body: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    for chunk in body.split(|&b| b == 0) {
        assert!(chunk.len() < 254);
        out.push(u8::try_from(chunk.len() + 1).unwrap());
        out.extend_from_slice(chunk);
    }
    out.push(0);
    out
}

#[test]
fn a_board_speaking_another_version_is_named() {
    let (host, mut board) = pair();
    let next = PROTOCOL_VERSION + 1;
    thread::spawn(move || {
        // Whatever arrives, answer with valid frames of the next version.
        let mut body = vec![next, 1, 2, 3, 4];
        body.extend_from_slice(&CRC.checksum(&body.clone()).to_le_bytes());
        let frame = cobs_frame(&body);
        let mut buf = [0u8; 256];
        for _ in 0..50 {
            let _ = board.receive(&mut buf, Duration::from_millis(20));
            if board.send(&frame).is_err() {
                return;
            }
        }
    });
    let options = ClientOptions {
        timeout: Duration::from_millis(300),
        ..ClientOptions::default()
    };
    match Client::connect(host, options) {
        Err(HostError::Incompatible { board, host }) => {
            assert_eq!((board, host), (next, PROTOCOL_VERSION));
            let text = HostError::Incompatible { board, host }.to_string();
            assert!(
                text.contains(&format!("protocol version {next}"))
                    && text.contains(&format!("this host {PROTOCOL_VERSION}")),
                "{text}"
            );
        }
        Err(e) => panic!("{e}"),
        Ok(_) => panic!("connected to a board of another version"),
    }
}

#[test]
fn a_silent_board_times_out_naming_the_request() {
    let (host, _board) = pair();
    let options = ClientOptions {
        timeout: Duration::from_millis(50),
        ..ClientOptions::default()
    };
    match Client::connect(host, options) {
        Err(HostError::Timeout { what, ms }) => {
            assert_eq!((what.as_str(), ms), ("identify", 50));
        }
        Err(e) => panic!("{e}"),
        Ok(_) => panic!("connected to nothing"),
    }
}
