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
}
