//! RTU framing by silence on the line, timed from the µs clock, and the serial-line
//! diagnostic counters.
//!
//! A character is 11 bit times (start, 8 data, parity or second stop, stop). Inside a
//! frame the silence between characters may be at most 1.5 character times (t1.5);
//! 3.5 character times of silence (t3.5) end a frame. Characters are time-stamped when
//! they have arrived (after their stop bit), so the silence before a character is its
//! arrival interval minus one character time. Above 19 200 baud the specification fixes t1.5 = 750 µs
//! and t3.5 = 1 750 µs, so that fast links do not need sub-millisecond timers.

use formwork_shared::frame::MAX_ADU;

/// Inter-character (t1.5) and inter-frame (t3.5) times in µs for a baud rate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Timing {
    /// One character on the wire (µs).
    pub char_us: u64,
    /// Longest allowed gap between characters of one frame (µs).
    pub t1_5_us: u64,
    /// Silence that ends a frame (µs).
    pub t3_5_us: u64,
}

impl Timing {
    /// Timing for `baud` bits per second (`baud` > 0).
    ///
    /// `t1.5 = 1.5·11·10⁶/baud` and `t3.5 = 3.5·11·10⁶/baud` µs up to 19 200 baud,
    /// 750 µs and 1 750 µs above.
    pub fn for_baud(baud: u32) -> Timing {
        let b = u64::from(baud.max(1));
        let char_us = 11_000_000 / b;
        if baud > 19_200 {
            return Timing {
                char_us,
                t1_5_us: 750,
                t3_5_us: 1_750,
            };
        }
        // Rounded up: a gap must exceed the time to count as one.
        let baud = b;
        Timing {
            char_us,
            t1_5_us: 16_500_000u64.div_ceil(baud),
            t3_5_us: 38_500_000u64.div_ceil(baud),
        }
    }
}

/// The serial-line diagnostic counters (FC 08 sub-functions 0B–12), wrapping at 2¹⁶.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counters {
    /// Frames with a good CRC, any unit (0B).
    pub bus_message: u16,
    /// Frames discarded for a bad CRC, bad length or a gap over t1.5 (0C).
    pub bus_comm_error: u16,
    /// Exception responses sent (0D).
    pub bus_exception: u16,
    /// Frames for this unit or broadcast (0E).
    pub server_message: u16,
    /// Frames for this unit or broadcast that got no response (0F).
    pub server_no_response: u16,
    /// Negative acknowledges (10): always 0, there are no program commands.
    pub server_nak: u16,
    /// Busy exceptions sent (11).
    pub server_busy: u16,
    /// Frames lost to a receive-buffer overrun (12).
    pub bus_char_overrun: u16,
}

/// What the receiver found when the line went silent for t3.5.
#[derive(Debug, PartialEq, Eq)]
pub enum Received<'a> {
    /// A frame delimited correctly (CRC not yet checked).
    Frame(&'a [u8]),
    /// Characters that broke the t1.5 rule: discarded.
    Gap,
    /// More than [`MAX_ADU`] characters: discarded.
    Overrun,
}

/// Collects characters into a frame and tells when it ended.
#[derive(Debug, Clone)]
pub struct Receiver {
    timing: Timing,
    buf: [u8; MAX_ADU],
    len: usize,
    last_us: u64,
    gap: bool,
    overrun: bool,
}

impl Receiver {
    /// An empty receiver with `timing`.
    pub fn new(timing: Timing) -> Receiver {
        Receiver {
            timing,
            buf: [0; MAX_ADU],
            len: 0,
            last_us: 0,
            gap: false,
            overrun: false,
        }
    }

    /// The timing in force.
    pub fn timing(&self) -> Timing {
        self.timing
    }

    /// Take one character received at `now_us`. Call [`Receiver::poll_end`] first with the
    /// same time, so that a character after t3.5 of silence starts a new frame.
    pub fn push(&mut self, byte: u8, now_us: u64) {
        if self.len > 0 || self.gap || self.overrun {
            let silence = now_us
                .saturating_sub(self.last_us)
                .saturating_sub(self.timing.char_us);
            if silence > self.timing.t1_5_us {
                self.gap = true;
            }
        }
        match self.buf.get_mut(self.len) {
            Some(slot) => {
                *slot = byte;
                self.len += 1;
            }
            None => self.overrun = true,
        }
        self.last_us = now_us;
    }

    /// Mark the frame being received as broken (a UART error): it is discarded when the
    /// line goes silent.
    pub fn discard(&mut self, now_us: u64) {
        self.gap = true;
        self.last_us = now_us;
    }

    /// Whether characters are pending (a frame is being received).
    pub fn busy(&self) -> bool {
        self.len > 0 || self.gap || self.overrun
    }

    /// If the line has been silent for t3.5 since the last character, end the frame and
    /// return it (or why it was discarded); the receiver is then empty again.
    pub fn poll_end(&mut self, now_us: u64) -> Option<Received<'_>> {
        if !self.busy() || now_us.saturating_sub(self.last_us) < self.timing.t3_5_us {
            return None;
        }
        let (len, gap, overrun) = (self.len, self.gap, self.overrun);
        self.len = 0;
        self.gap = false;
        self.overrun = false;
        Some(if overrun {
            Received::Overrun
        } else if gap {
            Received::Gap
        } else {
            Received::Frame(&self.buf[..len])
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timing_follows_the_baud_rate_up_to_19200_then_is_fixed() {
        // 9600 baud: 11 bits = 1145.8 µs per character.
        let t = |char_us, t1_5_us, t3_5_us| Timing {
            char_us,
            t1_5_us,
            t3_5_us,
        };
        assert_eq!(Timing::for_baud(9_600), t(1_145, 1_719, 4_011));
        assert_eq!(Timing::for_baud(19_200), t(572, 860, 2_006));
        assert_eq!(Timing::for_baud(115_200), t(95, 750, 1_750));
        assert_eq!(Timing::for_baud(0), Timing::for_baud(1));
    }

    #[test]
    fn silence_ends_a_frame_and_a_long_gap_discards_it() {
        let mut rx = Receiver::new(Timing::for_baud(115_200));
        rx.push(1, 1_000);
        rx.push(2, 1_845);
        assert_eq!(rx.poll_end(3_594), None);
        assert_eq!(rx.poll_end(3_595), Some(Received::Frame(&[1, 2])));
        assert_eq!(rx.poll_end(10_000), None);
        rx.push(1, 20_000);
        rx.push(2, 20_846);
        assert_eq!(rx.poll_end(30_000), Some(Received::Gap));
    }

    #[test]
    fn more_than_an_adu_overruns() {
        let mut rx = Receiver::new(Timing::for_baud(115_200));
        for i in 0..=MAX_ADU as u64 {
            rx.push(0, i * 10);
        }
        assert_eq!(rx.poll_end(1_000_000), Some(Received::Overrun));
    }
}
