//! The persistent record: boot counter and fault history, kept in two slots so that a
//! power cut during a write never loses what was stored before it.
//!
//! Layout of a slot (big-endian): sequence number (2 bytes), boot count (2), 8 fault
//! codes most recent first (16), CRC-16/MODBUS of the preceding 20 bytes (2). A slot
//! whose CRC does not match (blank, or torn by a power cut) holds nothing.
//!
//! Write rule: the new record goes to the slot that does *not* hold the current one,
//! with the current sequence number + 1; only then is it current. Read rule at boot:
//! of the slots that check, the one whose sequence number is newer — in serial-number
//! arithmetic, `a` is newer than `b` when `(a − b) mod 2¹⁶` lies in `1..2¹⁵` — so the
//! counter may wrap. A cut during a write leaves the other slot, the record before it,
//! untouched; a torn slot fails its CRC (a CRC-16 catches every error burst up to 16
//! bits and all but 2⁻¹⁶ of the rest) and boot reads the one before.

use crate::hal::{Persist, RECORD_LEN, RECORD_SLOTS};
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
    /// Serialize with sequence number `seq`.
    pub fn to_bytes(&self, seq: u16) -> [u8; RECORD_LEN] {
        let mut out = [0u8; RECORD_LEN];
        out[..2].copy_from_slice(&seq.to_be_bytes());
        out[2..4].copy_from_slice(&self.boot_count.to_be_bytes());
        for (i, f) in self.fault_history.iter().enumerate() {
            out[4 + 2 * i..6 + 2 * i].copy_from_slice(&f.to_be_bytes());
        }
        let crc = crc16(&out[..RECORD_LEN - 2]);
        out[RECORD_LEN - 2..].copy_from_slice(&crc.to_be_bytes());
        out
    }

    /// Deserialize into (sequence number, record); `None` when the CRC does not match.
    pub fn from_bytes(bytes: &[u8; RECORD_LEN]) -> Option<(u16, Record)> {
        let word = |i: usize| u16::from_be_bytes([bytes[i], bytes[i + 1]]);
        if crc16(&bytes[..RECORD_LEN - 2]) != word(RECORD_LEN - 2) {
            return None;
        }
        let mut fault_history = [0u16; 8];
        for (i, f) in fault_history.iter_mut().enumerate() {
            *f = word(4 + 2 * i);
        }
        Some((
            word(0),
            Record {
                boot_count: word(2),
                fault_history,
            },
        ))
    }

    /// Put a fault at the front of the history, dropping the oldest.
    pub fn push_fault(&mut self, fault: FaultCode) {
        self.fault_history.copy_within(0..7, 1);
        self.fault_history[0] = fault.as_u16();
    }
}

/// Whether sequence number `a` is newer than `b` (serial-number arithmetic).
fn newer(a: u16, b: u16) -> bool {
    (1..0x8000).contains(&a.wrapping_sub(b))
}

/// Which slot holds the current record and its sequence number.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Slots {
    /// The slot of the current record; `None` when neither slot holds one.
    current: Option<usize>,
    /// Its sequence number (0 when there is none).
    seq: u16,
}

impl Slots {
    /// Read both slots: the newest record that checks, and where it is (the default
    /// record when neither does).
    pub fn load<P: Persist + ?Sized>(persist: &mut P) -> (Record, Slots) {
        let mut best: Option<(usize, u16, Record)> = None;
        for slot in 0..RECORD_SLOTS {
            let mut bytes = [0u8; RECORD_LEN];
            if !persist.load(slot, &mut bytes) {
                continue;
            }
            if let Some((seq, record)) = Record::from_bytes(&bytes) {
                if best.is_none_or(|(_, s, _)| newer(seq, s)) {
                    best = Some((slot, seq, record));
                }
            }
        }
        match best {
            Some((slot, seq, record)) => (
                record,
                Slots {
                    current: Some(slot),
                    seq,
                },
            ),
            None => (
                Record::default(),
                Slots {
                    current: None,
                    seq: 0,
                },
            ),
        }
    }

    /// Store `record` in the slot not holding the current one, which then is current.
    pub fn store<P: Persist + ?Sized>(&mut self, persist: &mut P, record: &Record) {
        let slot = match self.current {
            Some(c) => (c + 1) % RECORD_SLOTS,
            None => 0,
        };
        let seq = self.seq.wrapping_add(1);
        persist.store(slot, &record.to_bytes(seq));
        self.current = Some(slot);
        self.seq = seq;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::vec::Vec;

    #[test]
    fn round_trips_and_rejects_corruption() {
        let mut r = Record {
            boot_count: 41,
            ..Record::default()
        };
        r.push_fault(FaultCode::Stall);
        r.push_fault(FaultCode::EStop);
        assert_eq!(r.fault_history[..3], [1, 6, 0]);
        let mut bytes = r.to_bytes(9);
        assert_eq!(Record::from_bytes(&bytes), Some((9, r)));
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

    #[test]
    fn sequence_numbers_compare_across_the_wrap() {
        assert!(newer(1, 0));
        assert!(newer(0, u16::MAX));
        assert!(newer(3, 0xFFF0));
        assert!(!newer(0, 1));
        assert!(!newer(5, 5));
        assert!(!newer(0x8000, 0));
    }

    /// Two slots of bytes as an EEPROM or flash holds them. A write programs bytes in
    /// order; `cut` stops it after that many bits, leaving the rest as `erased` says:
    /// the old content (EEPROM, byte-wise) or 0xFF (flash, page erased first).
    struct Flash {
        slots: [Option<[u8; RECORD_LEN]>; RECORD_SLOTS],
        cut_after_bits: Option<usize>,
        erase_first: bool,
    }

    impl Persist for Flash {
        fn load(&mut self, slot: usize, record: &mut [u8; RECORD_LEN]) -> bool {
            match self.slots[slot] {
                Some(b) => {
                    *record = b;
                    true
                }
                None => false,
            }
        }

        fn store(&mut self, slot: usize, record: &[u8; RECORD_LEN]) {
            let old = self.slots[slot].unwrap_or([0xFF; RECORD_LEN]);
            let mut bytes = if self.erase_first {
                [0xFF; RECORD_LEN]
            } else {
                old
            };
            let bits = self.cut_after_bits.unwrap_or(8 * RECORD_LEN);
            for i in 0..bits.min(8 * RECORD_LEN) {
                let (byte, bit) = (i / 8, 7 - i % 8);
                let mask = 1u8 << bit;
                bytes[byte] = (bytes[byte] & !mask) | (record[byte] & mask);
            }
            self.slots[slot] = Some(bytes);
        }
    }

    /// Records with successive boot counts and faults: what a controller stores.
    fn history(n: usize) -> Vec<Record> {
        let mut r = Record::default();
        (0..n)
            .map(|i| {
                r.boot_count = r.boot_count.wrapping_add(1);
                if i % 2 == 1 {
                    r.push_fault(FaultCode::ALL[1 + i % 8]);
                }
                r
            })
            .collect()
    }

    #[test]
    fn a_power_cut_anywhere_in_a_write_keeps_the_last_record_or_the_one_before() {
        // Cut points: after every byte of the write, and after every bit of its last
        // word (the CRC, which decides whether the new slot counts).
        let mut cuts: Vec<usize> = (0..=RECORD_LEN).map(|b| 8 * b).collect();
        cuts.extend((8 * (RECORD_LEN - 2)..8 * RECORD_LEN).filter(|b| b % 8 != 0));
        let records = history(5);
        let mut checked = 0;
        for erase_first in [false, true] {
            for before in 1..records.len() {
                for &cut in &cuts {
                    let mut flash = Flash {
                        slots: [None; RECORD_SLOTS],
                        cut_after_bits: None,
                        erase_first,
                    };
                    let (_, mut slots) = Slots::load(&mut flash);
                    for r in &records[..before] {
                        slots.store(&mut flash, r);
                    }
                    // Power fails while the next record is written.
                    flash.cut_after_bits = Some(cut);
                    slots.store(&mut flash, &records[before]);
                    let (read, _) = Slots::load(&mut flash);
                    let last = records[before];
                    let previous = records[before - 1];
                    assert!(
                        read == last || read == previous,
                        "cut after {cut} bits of write {before} (erase first: {erase_first}): \
                         read {read:?}"
                    );
                    if cut == 8 * RECORD_LEN {
                        assert_eq!(read, last, "a whole write is the current record");
                    }
                    checked += 1;
                }
            }
        }
        assert_eq!(checked, 2 * 4 * (RECORD_LEN + 1 + 14));
    }

    #[test]
    fn the_newer_slot_wins_and_writes_alternate() {
        let mut flash = Flash {
            slots: [None; RECORD_SLOTS],
            cut_after_bits: None,
            erase_first: false,
        };
        let (r, mut slots) = Slots::load(&mut flash);
        assert_eq!(r, Record::default());
        let records = history(3);
        slots.store(&mut flash, &records[0]);
        slots.store(&mut flash, &records[1]);
        assert!(flash.slots.iter().all(Option::is_some), "both slots used");
        slots.store(&mut flash, &records[2]);
        assert_eq!(Slots::load(&mut flash).0, records[2]);
        // Continue after a reboot: the next write goes to the older slot.
        let (_, mut slots) = Slots::load(&mut flash);
        let keep = flash.slots[slots.current.unwrap()];
        slots.store(&mut flash, &records[0]);
        assert_eq!(flash.slots[(slots.current.unwrap() + 1) % 2], keep);
        // Sequence numbers wrap: 0xFFFF then 0 is still newer.
        let mut wrap = Flash {
            slots: [
                Some(records[0].to_bytes(0xFFFF)),
                Some(records[1].to_bytes(0)),
            ],
            cut_after_bits: None,
            erase_first: false,
        };
        assert_eq!(Slots::load(&mut wrap).0, records[1]);
    }
}
