//! The RS-485 line: one shared wire on which every byte, from the host or from a
//! device, takes one character time, in order, and reaches every other station when
//! its stop bit has passed.
//!
//! A pseudo-terminal delivers bytes instantly; this queue gives them the times a real
//! line would (10 or 11 bits a character at the configured baud rate), and the
//! silence after the last byte is what ends a frame for the firmware. Two stations
//! transmitting at once are serialised rather than garbled — on a real half-duplex
//! bus that would be a collision, which a correct master never causes.

use std::collections::VecDeque;

use formwork_shared::crc::crc_ok;

/// Shortest Modbus RTU frame: unit, function code and the two CRC bytes.
const MIN_FRAME: usize = 4;

/// The host's frames in `chunk`, one read of the pseudo-terminal.
///
/// A pseudo-terminal keeps no timing, so hil_sim stamps each read with the time it
/// read it. On a loaded machine the reader can be kept off the CPU for longer than
/// the host's reply timeout; a request and its retry, written 100 ms apart, then
/// come as one read, and queued back to back they would reach the firmware as one
/// frame with a bad CRC — a loss that a real line, which carries the silence between
/// the two writes, does not have. A chunk that is one valid frame, or holds none (a
/// part of one, or bytes the host corrupted), stays whole; otherwise it is cut after
/// each prefix whose CRC checks. A chance CRC match inside a frame (1 in 65536 per
/// position) can only cut a chunk that would have been lost anyway.
pub fn split_frames(chunk: &[u8]) -> Vec<&[u8]> {
    if crc_ok(chunk) {
        return vec![chunk];
    }
    let mut frames = Vec::new();
    let mut start = 0;
    let mut end = start + MIN_FRAME;
    while end <= chunk.len() {
        if crc_ok(&chunk[start..end]) {
            frames.push(&chunk[start..end]);
            start = end;
            end = start + MIN_FRAME;
        } else {
            end += 1;
        }
    }
    if start < chunk.len() {
        frames.push(&chunk[start..]);
    }
    frames
}

/// Who put a byte on the wire.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    /// The host, through the pseudo-terminal.
    Host,
    /// The device at this index.
    Node(usize),
}

/// A byte in flight.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct WireByte {
    /// When its stop bit has passed, µs.
    pub end_us: u64,
    /// The byte as received (after any corruption).
    pub byte: u8,
    /// Its sender.
    pub from: Source,
}

/// The wire's timeline.
#[derive(Debug)]
pub struct Wire {
    char_us: f64,
    free_us: f64,
    queue: VecDeque<WireByte>,
}

impl Wire {
    /// A line whose characters take `char_s` seconds each.
    pub fn new(char_s: f64) -> Self {
        Self {
            char_us: char_s * 1e6,
            free_us: 0.0,
            queue: VecDeque::new(),
        }
    }

    /// Queue `bytes` from `from`, ready to send at `ready_us`: each starts when the
    /// wire is free and lasts one character time.
    pub fn send(&mut self, from: Source, ready_us: u64, bytes: impl IntoIterator<Item = u8>) {
        for byte in bytes {
            let start = self.free_us.max(ready_us as f64);
            self.free_us = start + self.char_us;
            self.queue.push_back(WireByte {
                end_us: self.free_us.ceil() as u64,
                byte,
                from,
            });
        }
    }

    /// When the last byte queued so far has passed, µs.
    pub fn idle_from_us(&self) -> u64 {
        self.free_us.ceil() as u64
    }

    /// When the next byte arrives, µs.
    pub fn next_us(&self) -> Option<u64> {
        self.queue.front().map(|b| b.end_us)
    }

    /// The next byte if it has arrived by `now_us`.
    pub fn pop_due(&mut self, now_us: u64) -> Option<WireByte> {
        if self.queue.front().is_some_and(|b| b.end_us <= now_us) {
            self.queue.pop_front()
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bytes_take_one_character_time_each_and_queue_behind_each_other() {
        // 115200 baud, 11 bits: 95.49 µs a character.
        let mut w = Wire::new(11.0 / 115_200.0);
        w.send(Source::Host, 1_000, [1, 2, 3]);
        w.send(Source::Node(0), 1_000, [9]);
        let ends: Vec<u64> = std::iter::from_fn(|| w.pop_due(u64::MAX).map(|b| b.end_us)).collect();
        assert_eq!(ends, [1_096, 1_191, 1_287, 1_382]);
        w.send(Source::Host, 10_000, [4]);
        assert_eq!(w.next_us(), Some(10_096));
        assert_eq!(w.pop_due(10_095), None);
        assert_eq!(w.pop_due(10_096).map(|b| b.byte), Some(4));
    }

    #[test]
    fn a_chunk_of_two_requests_is_cut_between_them_and_anything_else_stays_whole() {
        // FC 03 reads of unit 1: address 0, 2 registers; address 0x10, 1 register.
        let a = [0x01, 0x03, 0x00, 0x00, 0x00, 0x02, 0xC4, 0x0B];
        let mut b = [0x01, 0x03, 0x00, 0x10, 0x00, 0x01, 0, 0];
        let [lo, hi] = formwork_shared::crc::crc16(&b[..6]).to_le_bytes();
        b[6..].copy_from_slice(&[lo, hi]);
        assert!(crc_ok(&a) && crc_ok(&b));
        let two = [a, b].concat();
        assert_eq!(split_frames(&two), [&a[..], &b[..]]);
        assert_eq!(split_frames(&a), [&a[..]]);
        // A part of a frame, and a frame with a bit flipped, hold no valid frame.
        assert_eq!(split_frames(&a[..5]), [&a[..5]]);
        let mut bad = a;
        bad[3] ^= 0x10;
        assert_eq!(split_frames(&bad), [&bad[..]]);
        // A valid frame followed by the start of the next: the rest stays together.
        let torn = [&a[..], &b[..3]].concat();
        assert_eq!(split_frames(&torn), [&a[..], &b[..3]]);
    }
}
