//! Response PDUs: encoding (the firmware) and decoding (tests, simulators, tools).

use super::{be16, function, AduWriter, Overflow, Words};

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
