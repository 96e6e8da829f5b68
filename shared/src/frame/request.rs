//! Request PDUs: decoding with the exception each malformation earns, and encoding.

use super::{be16, function, AduWriter, Exception, Overflow, Words, MAX_READ, MAX_WRITE};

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
