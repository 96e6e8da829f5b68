//! One RS-485 bus as the host sees it: Modbus RTU requests through tokio-modbus, each
//! with a timeout sized from its wire time, bounded retries with exponential backoff,
//! and registers addressed only through the shared register map.
//!
//! Retries cover what a bus loses: a reply that never comes (dropped, or the request
//! was corrupted and the server stayed silent), a reply that does not decode
//! (corrupted: tokio-modbus resynchronises and finally times out) and a reply of the
//! wrong size. An exception reply is an answer, never retried here: the caller decides
//! what it means.
//!
//! Modbus RTU has no transaction id, so a reply that comes after its attempt timed out
//! looks like the answer to whatever is asked next — the 25-register status block
//! taken for the reply to a 2-register read, or worse, a same-sized block taken for
//! another. Every request therefore first discards whatever the port has received
//! and nobody has read (`Port`): on a half-duplex bus nothing already received can
//! answer a request that has not been sent yet.

use std::pin::Pin;
use std::task::{Context as TaskContext, Poll};
use std::time::Duration;

use formwork_shared::frame::Exception;
use formwork_shared::registers::{self as reg, Kind, Register};
use tokio::io::{AsyncRead, AsyncWrite, ReadBuf};
use tokio_modbus::client::{Context, Reader, Writer};
use tokio_modbus::prelude::SlaveContext;
use tokio_modbus::Slave;
use tokio_serial::{ClearBuffer, SerialPort, SerialPortBuilderExt, SerialStream};

use super::description::{BusConfig, ClientConfig, Parity};

/// What went wrong with one request.
#[derive(Debug, thiserror::Error)]
pub enum BusError {
    /// The serial port could not be opened.
    #[error("cannot open serial port {port}: {source}")]
    Open {
        /// The port path.
        port: String,
        /// The cause.
        source: tokio_serial::Error,
    },
    /// No valid reply within every attempt.
    #[error("unit {unit}: no valid reply to {what} in {attempts} attempts (last: {last})")]
    NoReply {
        /// The unit id.
        unit: u8,
        /// The request.
        what: String,
        /// Attempts made.
        attempts: u32,
        /// The last failure.
        last: String,
    },
    /// The device answered with an exception.
    #[error("unit {unit}: {what} refused with exception {code:02}{}", exception_name(*.code))]
    Exception {
        /// The unit id.
        unit: u8,
        /// The request.
        what: String,
        /// The exception code.
        code: u8,
    },
}

fn exception_name(code: u8) -> &'static str {
    match Exception::from_code(code) {
        Some(Exception::IllegalFunction) => " (illegal function)",
        Some(Exception::IllegalDataAddress) => " (illegal data address)",
        Some(Exception::IllegalDataValue) => " (illegal data value)",
        Some(Exception::ServerDeviceFailure) => " (refused in this state)",
        Some(Exception::ServerDeviceBusy) => " (busy: motion in progress)",
        None => "",
    }
}

impl BusError {
    /// The exception, when the device answered with one of ours.
    pub fn exception(&self) -> Option<Exception> {
        match self {
            BusError::Exception { code, .. } => Exception::from_code(*code),
            _ => None,
        }
    }
}

/// Counters of the traffic so far.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct BusStats {
    /// Requests asked for by callers.
    pub requests: u64,
    /// Attempts on the wire (requests + retries).
    pub attempts: u64,
    /// Attempts that got no valid reply in time.
    pub timeouts: u64,
    /// Attempts that got an undecodable or mismatched reply.
    pub bad_replies: u64,
    /// Exception replies.
    pub exceptions: u64,
}

/// The host's end of the bus.
pub struct Bus {
    /// `None` after a transport error closed it; reopened before the next attempt.
    ctx: Option<Context>,
    port: String,
    line: BusConfig,
    cfg: ClientConfig,
    stats: BusStats,
    /// Earliest start of the next request: the t3.5 silence after the last frame,
    /// without which every station would read the last reply and the next request
    /// as one (bad) frame.
    quiet_until: tokio::time::Instant,
}

/// Time every controller gets to execute a broadcast before the next request, s.
const BROADCAST_TURNAROUND_S: f64 = 0.005;

/// Longest wait between retries, s.
const MAX_BACKOFF_S: f64 = 0.1;

impl Bus {
    /// Open the serial port `port` with the line settings of `line`.
    pub fn open(port: &str, line: &BusConfig, cfg: &ClientConfig) -> Result<Bus, BusError> {
        Ok(Bus {
            ctx: Some(Self::connect(port, line)?),
            port: port.to_string(),
            line: line.clone(),
            cfg: cfg.clone(),
            stats: BusStats::default(),
            quiet_until: tokio::time::Instant::now(),
        })
    }

    /// A fresh Modbus context on the port: also the way back after a transport error,
    /// after which tokio-modbus's framed stream stays closed.
    fn connect(port: &str, line: &BusConfig) -> Result<Context, BusError> {
        let parity = match line.parity {
            Parity::None => tokio_serial::Parity::None,
            Parity::Even => tokio_serial::Parity::Even,
            Parity::Odd => tokio_serial::Parity::Odd,
        };
        let stop = match line.effective_stop_bits() {
            1 => tokio_serial::StopBits::One,
            _ => tokio_serial::StopBits::Two,
        };
        let stream = tokio_serial::new(port, line.baud)
            .data_bits(tokio_serial::DataBits::Eight)
            .parity(parity)
            .stop_bits(stop)
            .open_native_async()
            .map_err(|source| BusError::Open {
                port: port.to_string(),
                source,
            })?;
        // Bytes left in the port by an earlier session are no reply to us.
        SerialPort::clear(&stream, ClearBuffer::All).map_err(|source| BusError::Open {
            port: port.to_string(),
            source,
        })?;
        Ok(tokio_modbus::client::rtu::attach_slave(
            Port(stream),
            Slave(1),
        ))
    }

    /// Traffic counters so far.
    pub fn stats(&self) -> BusStats {
        self.stats
    }

    fn t35(&self) -> Duration {
        Duration::from_secs_f64(self.line.t35_s())
    }

    /// Per-attempt timeout: the wire time of request and reply plus the configured
    /// reply timeout.
    fn attempt_timeout(&self, req_bytes: usize, resp_bytes: usize) -> Duration {
        Duration::from_secs_f64(
            self.line.round_trip_wire_s(req_bytes, resp_bytes) + self.cfg.reply_timeout_s,
        )
    }

    /// Run one request with timeout and retries. `op` issues it on the context; a
    /// reply that `check` rejects counts as a bad reply and is retried.
    async fn call<T, F>(
        &mut self,
        unit: u8,
        what: &str,
        sizes: (usize, usize),
        check: impl Fn(&T) -> Result<(), String>,
        mut op: F,
    ) -> Result<T, BusError>
    where
        F: for<'c> FnMut(
            &'c mut Context,
        ) -> std::pin::Pin<
            Box<dyn std::future::Future<Output = tokio_modbus::Result<T>> + Send + 'c>,
        >,
    {
        self.stats.requests += 1;
        let timeout = self.attempt_timeout(sizes.0, sizes.1);
        let attempts = 1 + self.cfg.retries;
        let mut last = String::new();
        for attempt in 0..attempts {
            if attempt > 0 {
                let backoff = (self.cfg.backoff_s * f64::from(1u32 << (attempt - 1).min(16)))
                    .min(MAX_BACKOFF_S);
                tokio::time::sleep(Duration::from_secs_f64(backoff)).await;
            }
            self.stats.attempts += 1;
            let ctx = match self.ctx.as_mut() {
                Some(ctx) => ctx,
                None => match Self::connect(&self.port, &self.line) {
                    Ok(ctx) => self.ctx.insert(ctx),
                    Err(e) => {
                        last = e.to_string();
                        continue;
                    }
                },
            };
            ctx.set_slave(Slave(unit));
            tokio::time::sleep_until(self.quiet_until).await;
            let outcome = tokio::time::timeout(timeout, op(ctx)).await;
            self.quiet_until = tokio::time::Instant::now() + self.t35();
            match outcome {
                Err(_) => {
                    self.stats.timeouts += 1;
                    last = format!("timed out after {:.1} ms", timeout.as_secs_f64() * 1e3);
                }
                Ok(Err(e)) => {
                    self.stats.bad_replies += 1;
                    last = e.to_string();
                    if matches!(e, tokio_modbus::Error::Transport(_)) {
                        self.ctx = None;
                    }
                }
                Ok(Ok(Err(code))) => {
                    self.stats.exceptions += 1;
                    return Err(BusError::Exception {
                        unit,
                        what: what.to_string(),
                        code: u8::from(code),
                    });
                }
                Ok(Ok(Ok(v))) => match check(&v) {
                    Ok(()) => return Ok(v),
                    Err(why) => {
                        self.stats.bad_replies += 1;
                        last = why;
                    }
                },
            }
            tracing::debug!(unit, what, attempt, %last, "request failed");
        }
        Err(BusError::NoReply {
            unit,
            what: what.to_string(),
            attempts,
            last,
        })
    }

    /// Read the registers `first..=last` (whole registers, address order) with FC 03.
    pub async fn read_range(
        &mut self,
        unit: u8,
        first: &Register,
        last: &Register,
    ) -> Result<Vec<u16>, BusError> {
        let (addr, count) = (first.addr, last.last_addr() - first.addr + 1);
        let what = format!("read {}..={}", first.name, last.name);
        let check = |w: &Vec<u16>| {
            if w.len() == usize::from(count) {
                Ok(())
            } else {
                Err(format!("{} registers instead of {count}", w.len()))
            }
        };
        self.call(unit, &what, (8, 5 + 2 * usize::from(count)), check, |ctx| {
            Box::pin(ctx.read_holding_registers(addr, count))
        })
        .await
    }

    /// Write consecutive registers starting at `first` with FC 16.
    pub async fn write_words(
        &mut self,
        unit: u8,
        first: &Register,
        words: &[u16],
    ) -> Result<(), BusError> {
        let what = format!("write {} (+{} words)", first.name, words.len());
        let addr = first.addr;
        let data = words.to_vec();
        self.call(
            unit,
            &what,
            (9 + 2 * words.len(), 8),
            |_| Ok(()),
            move |ctx| {
                let data = data.clone();
                Box::pin(async move { ctx.write_multiple_registers(addr, &data).await })
            },
        )
        .await
    }

    /// Write one register (FC 06 for a `u16`, FC 16 for an `i32`).
    pub async fn write(&mut self, unit: u8, r: &Register, raw: i32) -> Result<(), BusError> {
        match r.kind {
            Kind::I32 => self.write_words(unit, r, &reg::i32_to_words(raw)).await,
            Kind::U16 => {
                let (addr, v) = (r.addr, raw as u16);
                let what = format!("write {} = {raw}", r.name);
                self.call(
                    unit,
                    &what,
                    (8, 8),
                    |_| Ok(()),
                    move |ctx| Box::pin(ctx.write_single_register(addr, v)),
                )
                .await
            }
        }
    }

    /// Write a `u16` register on every device at once (unit 0). Broadcasts get no
    /// reply, so this only waits for the frame to leave and the bus to fall silent.
    pub async fn broadcast(&mut self, r: &Register, raw: u16) {
        self.stats.requests += 1;
        self.stats.attempts += 1;
        if self.ctx.is_none() {
            self.ctx = Self::connect(&self.port, &self.line).ok();
        }
        let Some(ctx) = self.ctx.as_mut() else {
            return;
        };
        ctx.set_slave(Slave(0));
        let addr = r.addr;
        tokio::time::sleep_until(self.quiet_until).await;
        let wire = Duration::from_secs_f64(8.0 * self.line.char_time_s() + 0.001);
        // The wait for a reply that a broadcast never gets ends with the timeout.
        let _ = tokio::time::timeout(wire, ctx.write_single_register(addr, raw)).await;
        // Every controller executes it at its t3.5; then the line is free again.
        self.quiet_until = tokio::time::Instant::now()
            + self.t35()
            + Duration::from_secs_f64(BROADCAST_TURNAROUND_S);
    }
}

/// The serial port as the RTU client drives it: every write — a request going out —
/// first discards what the port has received and nobody has read (see the module
/// doc). A write split over several calls discards again before each part, which
/// loses nothing: the reply cannot start before the request has ended.
#[derive(Debug)]
struct Port(SerialStream);

impl AsyncRead for Port {
    fn poll_read(
        mut self: Pin<&mut Self>,
        cx: &mut TaskContext<'_>,
        buf: &mut ReadBuf<'_>,
    ) -> Poll<std::io::Result<()>> {
        Pin::new(&mut self.0).poll_read(cx, buf)
    }
}

impl AsyncWrite for Port {
    fn poll_write(
        mut self: Pin<&mut Self>,
        cx: &mut TaskContext<'_>,
        buf: &[u8],
    ) -> Poll<std::io::Result<usize>> {
        if let Err(e) = SerialPort::clear(&self.0, ClearBuffer::Input) {
            return Poll::Ready(Err(std::io::Error::other(e)));
        }
        Pin::new(&mut self.0).poll_write(cx, buf)
    }

    fn poll_flush(mut self: Pin<&mut Self>, cx: &mut TaskContext<'_>) -> Poll<std::io::Result<()>> {
        Pin::new(&mut self.0).poll_flush(cx)
    }

    fn poll_shutdown(
        mut self: Pin<&mut Self>,
        cx: &mut TaskContext<'_>,
    ) -> Poll<std::io::Result<()>> {
        Pin::new(&mut self.0).poll_shutdown(cx)
    }
}

#[cfg(test)]
mod tests;
