//! Modbus RTU frames: the ADU (unit id, PDU, CRC), request and response PDUs for the
//! function codes the rig speaks (03, 04, 06, 16, 08, 43/14) and the exception codes.
//!
//! Everything is zero-copy over byte slices and allocation-free; decoding never panics
//! and answers malformed input with the exception code the specification prescribes.
//! Multi-byte fields are big-endian except the CRC (see [`crate::crc`]).

use crate::crc::{crc16, crc_ok};

/// Largest RTU ADU in bytes (unit id + 253-byte PDU + CRC).
pub const MAX_ADU: usize = 256;
/// Unit id 0: a broadcast, executed by every server and answered by none.
pub const BROADCAST: u8 = 0;
/// Most registers one FC 03/04 may read.
pub const MAX_READ: u16 = 125;
/// Most registers one FC 16 may write.
pub const MAX_WRITE: u16 = 123;

/// Function codes.
pub mod function {
    /// Read holding registers.
    pub const READ_HOLDING: u8 = 0x03;
    /// Read input registers.
    pub const READ_INPUT: u8 = 0x04;
    /// Write single register.
    pub const WRITE_SINGLE: u8 = 0x06;
    /// Diagnostics (serial line only).
    pub const DIAGNOSTICS: u8 = 0x08;
    /// Write multiple registers.
    pub const WRITE_MULTIPLE: u8 = 0x10;
    /// Encapsulated interface transport (MEI); with MEI type 0x0E: read device id.
    pub const ENCAPSULATED: u8 = 0x2B;
    /// MEI type of "read device identification".
    pub const MEI_DEVICE_ID: u8 = 0x0E;
}

/// FC 08 sub-functions served.
pub mod diag {
    /// Echo the request data.
    pub const RETURN_QUERY_DATA: u16 = 0x00;
    /// Reset all counters to zero.
    pub const CLEAR_COUNTERS: u16 = 0x0A;
    /// Frames with a good CRC seen on the bus (any unit).
    pub const BUS_MESSAGE_COUNT: u16 = 0x0B;
    /// Frames discarded for a bad CRC or broken timing.
    pub const BUS_COMM_ERROR_COUNT: u16 = 0x0C;
    /// Exception responses sent.
    pub const BUS_EXCEPTION_COUNT: u16 = 0x0D;
    /// Frames addressed to this unit or broadcast.
    pub const SERVER_MESSAGE_COUNT: u16 = 0x0E;
    /// Frames addressed to this unit or broadcast that got no response.
    pub const SERVER_NO_RESPONSE_COUNT: u16 = 0x0F;
    /// Negative acknowledges sent (always 0: no programming commands).
    pub const SERVER_NAK_COUNT: u16 = 0x10;
    /// Busy exceptions (06) sent.
    pub const SERVER_BUSY_COUNT: u16 = 0x11;
    /// Frames lost because they overran the receive buffer.
    pub const BUS_CHARACTER_OVERRUN_COUNT: u16 = 0x12;
}

/// Modbus exception codes the firmware answers with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Exception {
    /// 01: function code (or sub-function, MEI type) not supported.
    IllegalFunction = 1,
    /// 02: an address is not in the map, splits an `i32` pair, or is read-only.
    IllegalDataAddress = 2,
    /// 03: malformed request, or a value outside the register's range or the travel.
    IllegalDataValue = 3,
    /// 04: the state machine refuses the request now (not homed, not armed, faulted).
    ServerDeviceFailure = 4,
    /// 06: refused because a motion is in progress; retry when it is over.
    ServerDeviceBusy = 6,
}

impl Exception {
    /// The exception code byte.
    pub fn code(self) -> u8 {
        self as u8
    }

    /// The exception for a code byte, if it is one of ours.
    pub fn from_code(code: u8) -> Option<Exception> {
        match code {
            1 => Some(Exception::IllegalFunction),
            2 => Some(Exception::IllegalDataAddress),
            3 => Some(Exception::IllegalDataValue),
            4 => Some(Exception::ServerDeviceFailure),
            6 => Some(Exception::ServerDeviceBusy),
            _ => None,
        }
    }

    /// The specification's name.
    pub fn name(self) -> &'static str {
        match self {
            Exception::IllegalFunction => "illegal function",
            Exception::IllegalDataAddress => "illegal data address",
            Exception::IllegalDataValue => "illegal data value",
            Exception::ServerDeviceFailure => "server device failure",
            Exception::ServerDeviceBusy => "server device busy",
        }
    }
}

/// A sequence of 16-bit words: either big-endian bytes from a frame or values to encode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Words<'a> {
    /// Big-endian pairs as on the wire (even length).
    Bytes(&'a [u8]),
    /// Native values.
    Values(&'a [u16]),
}

impl<'a> Words<'a> {
    /// Number of words.
    pub fn len(&self) -> usize {
        match self {
            Words::Bytes(b) => b.len() / 2,
            Words::Values(v) => v.len(),
        }
    }

    /// Whether there are no words.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Word `i`, if present.
    pub fn get(&self, i: usize) -> Option<u16> {
        match self {
            Words::Bytes(b) => {
                let hi = *b.get(2 * i)?;
                let lo = *b.get(2 * i + 1)?;
                Some(u16::from_be_bytes([hi, lo]))
            }
            Words::Values(v) => v.get(i).copied(),
        }
    }

    /// All words in order.
    pub fn iter(&self) -> impl Iterator<Item = u16> + 'a {
        let w = *self;
        (0..w.len()).filter_map(move |i| w.get(i))
    }
}

/// Why a byte sequence is not a frame. Either way the server stays silent.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameError {
    /// Fewer than 4 bytes (unit, function, CRC) or more than [`MAX_ADU`].
    BadLength,
    /// The CRC does not match.
    BadCrc,
}

/// A CRC-checked RTU frame split into unit id and PDU.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Adu<'a> {
    /// Addressed unit (0 = broadcast).
    pub unit: u8,
    /// Function code and data.
    pub pdu: &'a [u8],
}

/// Check length and CRC of a complete frame and split it.
pub fn parse_adu(frame: &[u8]) -> Result<Adu<'_>, FrameError> {
    if frame.len() < 4 || frame.len() > MAX_ADU {
        return Err(FrameError::BadLength);
    }
    if !crc_ok(frame) {
        return Err(FrameError::BadCrc);
    }
    Ok(Adu {
        unit: frame[0],
        pdu: &frame[1..frame.len() - 2],
    })
}

/// Encoding ran out of buffer space (the frame would exceed the buffer or [`MAX_ADU`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Overflow;

/// Appends fields to a frame buffer and closes it with the CRC; every write is
/// bounds-checked, the first overflow sticks.
pub struct AduWriter<'b> {
    buf: &'b mut [u8],
    len: usize,
    overflow: bool,
}

impl<'b> AduWriter<'b> {
    /// Start a frame for `unit` in `buf`.
    pub fn new(buf: &'b mut [u8], unit: u8) -> Self {
        let mut w = AduWriter {
            buf,
            len: 0,
            overflow: false,
        };
        w.u8(unit);
        w
    }

    /// Append one byte.
    pub fn u8(&mut self, b: u8) -> &mut Self {
        let limit = self.buf.len().min(MAX_ADU - 2);
        match self.buf.get_mut(self.len) {
            Some(slot) if self.len < limit => {
                *slot = b;
                self.len += 1;
            }
            _ => self.overflow = true,
        }
        self
    }

    /// Append a big-endian word.
    pub fn u16(&mut self, v: u16) -> &mut Self {
        let [hi, lo] = v.to_be_bytes();
        self.u8(hi).u8(lo)
    }

    /// Append raw bytes.
    pub fn bytes(&mut self, bytes: &[u8]) -> &mut Self {
        for &b in bytes {
            self.u8(b);
        }
        self
    }

    /// Append the CRC; returns the frame length.
    pub fn finish(&mut self) -> Result<usize, Overflow> {
        if self.overflow || self.len + 2 > self.buf.len() {
            return Err(Overflow);
        }
        let [lo, hi] = crc16(&self.buf[..self.len]).to_le_bytes();
        self.buf[self.len] = lo;
        self.buf[self.len + 1] = hi;
        Ok(self.len + 2)
    }
}

pub(crate) fn be16(pdu: &[u8], at: usize) -> Option<u16> {
    Some(u16::from_be_bytes([*pdu.get(at)?, *pdu.get(at + 1)?]))
}

mod request;
mod response;

pub use request::Request;
pub use response::{DeviceObjects, Response, ResponseError};

#[cfg(test)]
mod tests;
