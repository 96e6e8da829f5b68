//! CRC-16/MODBUS: the check sequence at the end of every RTU frame.
//!
//! Polynomial x¹⁶ + x¹⁵ + x² + 1 processed LSB-first (reflected constant `0xA001`),
//! initial value `0xFFFF`, no final XOR. On the wire the CRC is sent **low byte first**,
//! unlike every other 16-bit field of the protocol.

/// Byte-wise lookup table, built at compile time so the firmware spends no RAM on it.
const TABLE: [u16; 256] = build_table();

const fn build_table() -> [u16; 256] {
    let mut table = [0u16; 256];
    let mut i = 0;
    while i < 256 {
        let mut crc = i as u16;
        let mut bit = 0;
        while bit < 8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xA001
            } else {
                crc >> 1
            };
            bit += 1;
        }
        table[i] = crc;
        i += 1;
    }
    table
}

/// CRC-16/MODBUS of `data` (unitless 16-bit check value).
pub fn crc16(data: &[u8]) -> u16 {
    data.iter().fold(0xFFFF, |crc, &b| {
        (crc >> 8) ^ TABLE[usize::from((crc as u8) ^ b)]
    })
}

/// Whether `frame` ends with the correct CRC (low byte first) over all preceding bytes.
/// Frames shorter than the two CRC bytes are never valid.
pub fn crc_ok(frame: &[u8]) -> bool {
    match frame.len().checked_sub(2) {
        Some(n) if n > 0 => {
            let (body, tail) = frame.split_at(n);
            crc16(body) == u16::from_le_bytes([tail[0], tail[1]])
        }
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The CRC catalogue's check value for CRC-16/MODBUS over ASCII "123456789".
    #[test]
    fn catalogue_check_value() {
        assert_eq!(crc16(b"123456789"), 0x4B37);
    }

    /// The specification's example frame: read 2 holding registers at 0x0000 of unit 1
    /// ends in `C4 0B`.
    #[test]
    fn known_frame_checks() {
        let frame = [0x01, 0x03, 0x00, 0x00, 0x00, 0x02, 0xC4, 0x0B];
        assert_eq!(crc16(&frame[..6]), 0x0BC4);
        assert!(crc_ok(&frame));
        let mut bad = frame;
        bad[3] ^= 0x01;
        assert!(!crc_ok(&bad));
    }

    #[test]
    fn short_frames_are_never_valid() {
        assert!(!crc_ok(&[]));
        assert!(!crc_ok(&[0xFF]));
        assert!(!crc_ok(&[0xFF, 0xFF]));
    }
}
