//! Executes one decoded request against the machine and encodes the response.

use crate::machine::Machine;
use crate::rtu::Counters;
use formwork_shared::frame::{
    diag, function, AduWriter, Exception, Overflow, Request, Response, Words, MAX_ADU,
};
use formwork_shared::registers::{
    self as reg, check_range, lookup, Kind, RangeError, Register, Word,
};

/// Device identification objects (FC 43/14): vendor, product, firmware version.
const DEVICE_OBJECTS: [&str; 3] = ["formwork", "formwork-winch", env!("CARGO_PKG_VERSION")];
/// Conformity level: basic identification, stream and individual access.
const CONFORMITY: u8 = 0x81;

fn range_exception(_: RangeError) -> Exception {
    Exception::IllegalDataAddress
}

/// Every response here fits in an ADU; an overflow would be a bug, answered as 04.
fn encoded(r: Result<usize, Overflow>) -> Result<usize, Exception> {
    r.map_err(|_| Exception::ServerDeviceFailure)
}

/// The `(register, raw value)` pairs of a FC 16 write over a checked range.
struct RegisterValues<'a> {
    addr: u32,
    end: u32,
    words: Words<'a>,
    index: usize,
}

impl<'a> Iterator for RegisterValues<'a> {
    type Item = (&'static Register, i32);

    fn next(&mut self) -> Option<Self::Item> {
        if self.addr >= self.end {
            return None;
        }
        let (r, _) = lookup(u16::try_from(self.addr).ok()?)?;
        let raw = match r.kind {
            Kind::U16 => i32::from(self.words.get(self.index)?),
            Kind::I32 => {
                reg::words_to_i32([self.words.get(self.index)?, self.words.get(self.index + 1)?])
            }
        };
        self.addr += u32::from(r.kind.words());
        self.index += usize::from(r.kind.words());
        Some((r, raw))
    }
}

/// Execute `req` and encode the response for `unit` into `out`; returns its length.
/// The error is the exception to answer with instead.
pub fn execute(
    machine: &mut Machine,
    counters: &mut Counters,
    req: Request<'_>,
    unit: u8,
    now_us: u64,
    out: &mut [u8; MAX_ADU],
) -> Result<usize, Exception> {
    match req {
        Request::ReadHolding { addr, count } | Request::ReadInput { addr, count } => {
            check_range(addr, count).map_err(range_exception)?;
            let mut w = AduWriter::new(out, unit);
            // count ≤ 125 by decoding: 250 data bytes fit in a u8.
            w.u8(req.function()).u8((2 * count) as u8);
            let mut a = u32::from(addr);
            let end = a + u32::from(count);
            while a < end {
                let Some((r, _)) = lookup(a as u16) else {
                    break;
                };
                let raw = machine.read(r, now_us);
                match r.kind {
                    Kind::U16 => {
                        // u16 registers hold 0..=65535 by construction.
                        w.u16(raw as u16);
                    }
                    Kind::I32 => {
                        let [hi, lo] = reg::i32_to_words(raw);
                        w.u16(hi).u16(lo);
                    }
                }
                a += u32::from(r.kind.words());
            }
            encoded(w.finish())
        }
        Request::WriteSingle { addr, value } => {
            let (r, word) = lookup(addr).ok_or(Exception::IllegalDataAddress)?;
            if word != Word::Single {
                return Err(Exception::IllegalDataAddress);
            }
            machine.write_all(core::iter::once((r, i32::from(value))), now_us)?;
            encoded(Response::WriteSingle { addr, value }.encode(unit, out))
        }
        Request::WriteMultiple { addr, values } => {
            // At most 123 values by decoding.
            let count = values.len() as u16;
            check_range(addr, count).map_err(range_exception)?;
            let writes = RegisterValues {
                addr: u32::from(addr),
                end: u32::from(addr) + u32::from(count),
                words: values,
                index: 0,
            };
            machine.write_all(writes, now_us)?;
            encoded(Response::WriteMultiple { addr, count }.encode(unit, out))
        }
        Request::Diagnostics { sub, data } => diagnostics(counters, sub, data, unit, out),
        Request::ReadDeviceId { code, object } => device_id(code, object, unit, out),
    }
}

fn diagnostics(
    counters: &mut Counters,
    sub: u16,
    data: Words<'_>,
    unit: u8,
    out: &mut [u8; MAX_ADU],
) -> Result<usize, Exception> {
    let zero_data = data.len() == 1 && data.get(0) == Some(0);
    let value = match sub {
        diag::RETURN_QUERY_DATA => {
            return encoded(Response::Diagnostics { sub, data }.encode(unit, out));
        }
        diag::CLEAR_COUNTERS if zero_data => {
            *counters = Counters::default();
            0
        }
        diag::BUS_MESSAGE_COUNT if zero_data => counters.bus_message,
        diag::BUS_COMM_ERROR_COUNT if zero_data => counters.bus_comm_error,
        diag::BUS_EXCEPTION_COUNT if zero_data => counters.bus_exception,
        diag::SERVER_MESSAGE_COUNT if zero_data => counters.server_message,
        diag::SERVER_NO_RESPONSE_COUNT if zero_data => counters.server_no_response,
        diag::SERVER_NAK_COUNT if zero_data => counters.server_nak,
        diag::SERVER_BUSY_COUNT if zero_data => counters.server_busy,
        diag::BUS_CHARACTER_OVERRUN_COUNT if zero_data => counters.bus_char_overrun,
        diag::CLEAR_COUNTERS..=diag::BUS_CHARACTER_OVERRUN_COUNT => {
            return Err(Exception::IllegalDataValue)
        }
        _ => return Err(Exception::IllegalFunction),
    };
    let value = [value];
    encoded(
        Response::Diagnostics {
            sub,
            data: Words::Values(&value),
        }
        .encode(unit, out),
    )
}

fn device_id(code: u8, object: u8, unit: u8, out: &mut [u8; MAX_ADU]) -> Result<usize, Exception> {
    let last = DEVICE_OBJECTS.len() as u8 - 1;
    let (first, end) = match code {
        1 => (if object > last { 0 } else { object }, last),
        4 if object <= last => (object, object),
        _ => return Err(Exception::IllegalDataAddress),
    };
    let mut w = AduWriter::new(out, unit);
    w.u8(function::ENCAPSULATED)
        .u8(function::MEI_DEVICE_ID)
        .u8(code)
        .u8(CONFORMITY)
        .u8(0)
        .u8(0)
        .u8(end - first + 1);
    for id in first..=end {
        let value = DEVICE_OBJECTS[usize::from(id)].as_bytes();
        // Object strings are a few bytes long.
        w.u8(id).u8(value.len() as u8).bytes(value);
    }
    encoded(w.finish())
}
