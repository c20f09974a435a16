//! The checksum every frame of the link carries (`link::codec` builds the frames).

/// Length of the checksum after the body \[bytes\].
pub const CRC_LEN: usize = 4;

/// The checksum: CRC-32/ISO-HDLC (poly 0x04C11DB7 reflected, init and xorout
/// 0xFFFFFFFF), written little endian after the body.
pub const CRC: crc::Crc<u32> = crc::Crc::<u32>::new(&crc::CRC_32_ISO_HDLC);
