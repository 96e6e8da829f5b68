//! The persistent record: boot counter and fault history, CRC-protected so that a torn
//! or blank flash page reads as "nothing stored" instead of garbage.
//!
//! Layout (big-endian): boot count (2 bytes), 8 fault codes most recent first
//! (16 bytes), CRC-16/MODBUS of the preceding 18 bytes (2 bytes).

use crate::hal::RECORD_LEN;
use formwork_shared::crc::crc16;
use formwork_shared::state::FaultCode;

/// Boot counter and fault history.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Record {
    /// Power-ups counted so far (wraps).
    pub boot_count: u16,
    /// Fault codes, most recent first; 0 = empty slot.
    pub fault_history: [u16; 8],
}

impl Record {
    /// Serialize.
    pub fn to_bytes(&self) -> [u8; RECORD_LEN] {
        let mut out = [0u8; RECORD_LEN];
        out[..2].copy_from_slice(&self.boot_count.to_be_bytes());
        for (i, f) in self.fault_history.iter().enumerate() {
            out[2 + 2 * i..4 + 2 * i].copy_from_slice(&f.to_be_bytes());
        }
        let crc = crc16(&out[..RECORD_LEN - 2]);
        out[RECORD_LEN - 2..].copy_from_slice(&crc.to_be_bytes());
        out
    }

    /// Deserialize; `None` when the CRC does not match.
    pub fn from_bytes(bytes: &[u8; RECORD_LEN]) -> Option<Record> {
        let word = |i: usize| u16::from_be_bytes([bytes[i], bytes[i + 1]]);
        if crc16(&bytes[..RECORD_LEN - 2]) != word(RECORD_LEN - 2) {
            return None;
        }
        let mut fault_history = [0u16; 8];
        for (i, f) in fault_history.iter_mut().enumerate() {
            *f = word(2 + 2 * i);
        }
        Some(Record {
            boot_count: word(0),
            fault_history,
        })
    }

    /// Put a fault at the front of the history, dropping the oldest.
    pub fn push_fault(&mut self, fault: FaultCode) {
        self.fault_history.copy_within(0..7, 1);
        self.fault_history[0] = fault.as_u16();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_and_rejects_corruption() {
        let mut r = Record {
            boot_count: 41,
            ..Record::default()
        };
        r.push_fault(FaultCode::Stall);
        r.push_fault(FaultCode::EStop);
        assert_eq!(r.fault_history[..3], [1, 6, 0]);
        let mut bytes = r.to_bytes();
        assert_eq!(Record::from_bytes(&bytes), Some(r));
        bytes[5] ^= 0x10;
        assert_eq!(Record::from_bytes(&bytes), None);
        assert_eq!(Record::from_bytes(&[0xFF; RECORD_LEN]), None);
    }

    #[test]
    fn history_keeps_the_last_eight() {
        let mut r = Record::default();
        for _ in 0..8 {
            r.push_fault(FaultCode::CommLoss);
        }
        r.push_fault(FaultCode::OverTension);
        assert_eq!(r.fault_history, [5, 2, 2, 2, 2, 2, 2, 2]);
    }
}
