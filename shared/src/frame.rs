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

fn be16(pdu: &[u8], at: usize) -> Option<u16> {
    Some(u16::from_be_bytes([*pdu.get(at)?, *pdu.get(at + 1)?]))
}

/// A request PDU.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Request<'a> {
    /// FC 03: `count` registers from `addr`.
    ReadHolding {
        /// First address.
        addr: u16,
        /// Number of registers (1..=125).
        count: u16,
    },
    /// FC 04: `count` registers from `addr` (same address space as FC 03).
    ReadInput {
        /// First address.
        addr: u16,
        /// Number of registers (1..=125).
        count: u16,
    },
    /// FC 06: one register.
    WriteSingle {
        /// Address.
        addr: u16,
        /// Raw value.
        value: u16,
    },
    /// FC 16: consecutive registers from `addr`.
    WriteMultiple {
        /// First address.
        addr: u16,
        /// Raw values (1..=123).
        values: Words<'a>,
    },
    /// FC 08 with a sub-function and its data.
    Diagnostics {
        /// Sub-function.
        sub: u16,
        /// Data words (echoed by sub-function 00).
        data: Words<'a>,
    },
    /// FC 43 / MEI 14: read device identification.
    ReadDeviceId {
        /// 1 basic stream, 2 regular, 3 extended, 4 one object.
        code: u8,
        /// First (or only) object id.
        object: u8,
    },
}

impl<'a> Request<'a> {
    /// Decode a request PDU; the error is the exception to answer with.
    pub fn parse(pdu: &'a [u8]) -> Result<Request<'a>, Exception> {
        let (&fc, body) = pdu.split_first().ok_or(Exception::IllegalFunction)?;
        let field = |at| be16(body, at).ok_or(Exception::IllegalDataValue);
        match fc {
            function::READ_HOLDING | function::READ_INPUT => {
                if body.len() != 4 {
                    return Err(Exception::IllegalDataValue);
                }
                let (addr, count) = (field(0)?, field(2)?);
                if count == 0 || count > MAX_READ {
                    return Err(Exception::IllegalDataValue);
                }
                Ok(if fc == function::READ_HOLDING {
                    Request::ReadHolding { addr, count }
                } else {
                    Request::ReadInput { addr, count }
                })
            }
            function::WRITE_SINGLE => {
                if body.len() != 4 {
                    return Err(Exception::IllegalDataValue);
                }
                Ok(Request::WriteSingle {
                    addr: field(0)?,
                    value: field(2)?,
                })
            }
            function::WRITE_MULTIPLE => {
                let (addr, count) = (field(0)?, field(2)?);
                let byte_count = *body.get(4).ok_or(Exception::IllegalDataValue)?;
                let data = &body[5.min(body.len())..];
                if count == 0
                    || count > MAX_WRITE
                    || usize::from(byte_count) != 2 * usize::from(count)
                    || data.len() != usize::from(byte_count)
                {
                    return Err(Exception::IllegalDataValue);
                }
                Ok(Request::WriteMultiple {
                    addr,
                    values: Words::Bytes(data),
                })
            }
            function::DIAGNOSTICS => {
                let sub = field(0)?;
                let data = &body[2..];
                if data.is_empty() || data.len() % 2 != 0 {
                    return Err(Exception::IllegalDataValue);
                }
                Ok(Request::Diagnostics {
                    sub,
                    data: Words::Bytes(data),
                })
            }
            function::ENCAPSULATED => {
                if body.first() != Some(&function::MEI_DEVICE_ID) {
                    return Err(Exception::IllegalFunction);
                }
                if body.len() != 3 {
                    return Err(Exception::IllegalDataValue);
                }
                let (code, object) = (body[1], body[2]);
                if !(1..=4).contains(&code) {
                    return Err(Exception::IllegalDataValue);
                }
                Ok(Request::ReadDeviceId { code, object })
            }
            _ => Err(Exception::IllegalFunction),
        }
    }

    /// The function code.
    pub fn function(&self) -> u8 {
        match self {
            Request::ReadHolding { .. } => function::READ_HOLDING,
            Request::ReadInput { .. } => function::READ_INPUT,
            Request::WriteSingle { .. } => function::WRITE_SINGLE,
            Request::WriteMultiple { .. } => function::WRITE_MULTIPLE,
            Request::Diagnostics { .. } => function::DIAGNOSTICS,
            Request::ReadDeviceId { .. } => function::ENCAPSULATED,
        }
    }

    /// Encode as a complete ADU for `unit` into `buf`; returns the frame length.
    pub fn encode(&self, unit: u8, buf: &mut [u8]) -> Result<usize, Overflow> {
        let mut w = AduWriter::new(buf, unit);
        w.u8(self.function());
        match *self {
            Request::ReadHolding { addr, count } | Request::ReadInput { addr, count } => {
                w.u16(addr).u16(count);
            }
            Request::WriteSingle { addr, value } => {
                w.u16(addr).u16(value);
            }
            Request::WriteMultiple { addr, values } => {
                let n = u16::try_from(values.len()).map_err(|_| Overflow)?;
                let bytes = u8::try_from(2 * u32::from(n)).map_err(|_| Overflow)?;
                w.u16(addr).u16(n).u8(bytes);
                for v in values.iter() {
                    w.u16(v);
                }
            }
            Request::Diagnostics { sub, data } => {
                w.u16(sub);
                for v in data.iter() {
                    w.u16(v);
                }
            }
            Request::ReadDeviceId { code, object } => {
                w.u8(function::MEI_DEVICE_ID).u8(code).u8(object);
            }
        }
        w.finish()
    }
}

/// Device-identification objects of a FC 43/14 response: `(id, value)` pairs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DeviceObjects<'a> {
    raw: &'a [u8],
}

impl<'a> DeviceObjects<'a> {
    /// Iterate `(object id, value bytes)`; stops at the first truncated object.
    pub fn iter(&self) -> impl Iterator<Item = (u8, &'a [u8])> + 'a {
        let mut rest = self.raw;
        core::iter::from_fn(move || {
            let (&id, tail) = rest.split_first()?;
            let (&len, tail) = tail.split_first()?;
            let value = tail.get(..usize::from(len))?;
            rest = &tail[usize::from(len)..];
            Some((id, value))
        })
    }
}

/// A response PDU.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Response<'a> {
    /// FC 03 or 04: the register values.
    Registers {
        /// 0x03 or 0x04.
        function: u8,
        /// Values in address order.
        words: Words<'a>,
    },
    /// FC 06 echo.
    WriteSingle {
        /// Address written.
        addr: u16,
        /// Value written.
        value: u16,
    },
    /// FC 16 acknowledgement.
    WriteMultiple {
        /// First address written.
        addr: u16,
        /// Number of registers written.
        count: u16,
    },
    /// FC 08: the sub-function and its data (echo or a counter).
    Diagnostics {
        /// Sub-function.
        sub: u16,
        /// Data words.
        data: Words<'a>,
    },
    /// FC 43/14: identification objects.
    DeviceId {
        /// Read device id code of the request.
        code: u8,
        /// Conformity level (0x81: basic objects, stream and individual access).
        conformity: u8,
        /// 0xFF when more objects follow in another transaction.
        more_follows: u8,
        /// Object id to ask for next when `more_follows` is set.
        next_object: u8,
        /// Number of objects in `objects`.
        count: u8,
        /// The objects.
        objects: DeviceObjects<'a>,
    },
    /// An exception answer to `function`.
    Exception {
        /// The request's function code (without the 0x80 bit).
        function: u8,
        /// The exception code byte.
        code: u8,
    },
}

/// Why a response PDU could not be decoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ResponseError {
    /// Length or byte count inconsistent with the function code.
    Malformed,
    /// A function code this crate does not decode.
    UnknownFunction(u8),
}

impl<'a> Response<'a> {
    /// Decode a response PDU.
    pub fn parse(pdu: &'a [u8]) -> Result<Response<'a>, ResponseError> {
        let (&fc, body) = pdu.split_first().ok_or(ResponseError::Malformed)?;
        let field = |at| be16(body, at).ok_or(ResponseError::Malformed);
        if fc & 0x80 != 0 {
            if body.len() != 1 {
                return Err(ResponseError::Malformed);
            }
            return Ok(Response::Exception {
                function: fc & 0x7F,
                code: body[0],
            });
        }
        match fc {
            function::READ_HOLDING | function::READ_INPUT => {
                let (&n, data) = body.split_first().ok_or(ResponseError::Malformed)?;
                if data.len() != usize::from(n) || n % 2 != 0 {
                    return Err(ResponseError::Malformed);
                }
                Ok(Response::Registers {
                    function: fc,
                    words: Words::Bytes(data),
                })
            }
            function::WRITE_SINGLE | function::WRITE_MULTIPLE => {
                if body.len() != 4 {
                    return Err(ResponseError::Malformed);
                }
                let (addr, v) = (field(0)?, field(2)?);
                Ok(if fc == function::WRITE_SINGLE {
                    Response::WriteSingle { addr, value: v }
                } else {
                    Response::WriteMultiple { addr, count: v }
                })
            }
            function::DIAGNOSTICS => {
                let sub = field(0)?;
                let data = &body[2..];
                if data.len() % 2 != 0 {
                    return Err(ResponseError::Malformed);
                }
                Ok(Response::Diagnostics {
                    sub,
                    data: Words::Bytes(data),
                })
            }
            function::ENCAPSULATED => {
                if body.len() < 6 || body[0] != function::MEI_DEVICE_ID {
                    return Err(ResponseError::Malformed);
                }
                Ok(Response::DeviceId {
                    code: body[1],
                    conformity: body[2],
                    more_follows: body[3],
                    next_object: body[4],
                    count: body[5],
                    objects: DeviceObjects { raw: &body[6..] },
                })
            }
            other => Err(ResponseError::UnknownFunction(other)),
        }
    }

    /// Encode as a complete ADU for `unit` into `buf`; returns the frame length.
    pub fn encode(&self, unit: u8, buf: &mut [u8]) -> Result<usize, Overflow> {
        let mut w = AduWriter::new(buf, unit);
        match *self {
            Response::Registers { function, words } => {
                let n = u8::try_from(2 * words.len()).map_err(|_| Overflow)?;
                w.u8(function).u8(n);
                for v in words.iter() {
                    w.u16(v);
                }
            }
            Response::WriteSingle { addr, value } => {
                w.u8(function::WRITE_SINGLE).u16(addr).u16(value);
            }
            Response::WriteMultiple { addr, count } => {
                w.u8(function::WRITE_MULTIPLE).u16(addr).u16(count);
            }
            Response::Diagnostics { sub, data } => {
                w.u8(function::DIAGNOSTICS).u16(sub);
                for v in data.iter() {
                    w.u16(v);
                }
            }
            Response::DeviceId {
                code,
                conformity,
                more_follows,
                next_object,
                count,
                objects,
            } => {
                w.u8(function::ENCAPSULATED)
                    .u8(function::MEI_DEVICE_ID)
                    .u8(code)
                    .u8(conformity)
                    .u8(more_follows)
                    .u8(next_object)
                    .u8(count)
                    .bytes(objects.raw);
            }
            Response::Exception { function, code } => {
                w.u8(function | 0x80).u8(code);
            }
        }
        w.finish()
    }
}

impl<'a> DeviceObjects<'a> {
    /// Objects already laid out as `id, len, value…` triples.
    pub fn from_raw(raw: &'a [u8]) -> Self {
        DeviceObjects { raw }
    }
}

#[cfg(test)]
mod tests;
