//! `Controller`: the Modbus RTU server, state machine and safety stops on one HAL.
//!
//! Call [`Controller::poll`] in the main loop (or from a simulator's step): it reads
//! the bytes the UART has, ends frames by silence, answers, reads the sensors, runs the
//! safety checks and the motion profile, and commands the stepper. It holds no global
//! state, so a simulator may run many controllers on one bus.
//!
//! Poll period: the framing resolution and every stop deadline are one poll period, so
//! poll at least once per character time (≤ 1 ms at 9600 baud, ≤ 100 µs at 115 200).

use crate::hal::Hal;
use crate::machine::{Machine, Sensors};
use crate::persist::Slots;
use crate::rtu::{Counters, Received, Receiver, Timing};
use crate::server;
use crate::settings::Settings;
use formwork_shared::frame::{parse_adu, Exception, Request, Response, BROADCAST, MAX_ADU};
use formwork_shared::registers::Register;
use formwork_shared::spool::Drive;
use formwork_shared::state::{FaultCode, State};

/// Board constants fixed at build or installation time (not writable over the bus).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Config {
    /// Modbus unit id, 1..=247.
    pub unit_id: u8,
    /// Bus speed, bit/s (sets the t1.5 / t3.5 timing).
    pub baud: u32,
    /// Spool geometry and microsteps per drum revolution.
    pub drive: Drive,
    /// Encoder counts per drum revolution.
    pub encoder_counts_per_rev: u32,
}

/// Why a [`Config`] is rejected.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConfigError {
    /// Unit id outside 1..=247.
    UnitId(u8),
    /// Baud rate 0.
    Baud,
    /// Encoder resolution 0.
    EncoderResolution,
    /// The cord is too short for any travel above the default `TRAVEL_MIN`.
    CordTooShort,
}

/// The winch / actuator controller on a HAL `H`.
pub struct Controller<H: Hal> {
    hal: H,
    config: Config,
    rx: Receiver,
    machine: Machine,
    slots: Slots,
    counters: Counters,
    tx: [u8; MAX_ADU],
    tx_len: usize,
    tx_pos: usize,
}

/// Bytes read from the UART per poll at most, so one poll's work stays bounded.
const READ_BUDGET: usize = MAX_ADU;

impl<H: Hal> Controller<H> {
    /// Power up on `hal` with `config`: loads the persistent record; the first
    /// [`poll`](Controller::poll) finishes booting (boot counter +1, `NeedsHoming`).
    pub fn new(mut hal: H, config: Config) -> Result<Controller<H>, ConfigError> {
        if !(1..=247).contains(&config.unit_id) {
            return Err(ConfigError::UnitId(config.unit_id));
        }
        if config.baud == 0 {
            return Err(ConfigError::Baud);
        }
        if config.encoder_counts_per_rev == 0 {
            return Err(ConfigError::EncoderResolution);
        }
        let cord_um = libm::round(config.drive.spool.cord_length() * 1e6) as i64;
        let settings = Settings::for_cord(cord_um).ok_or(ConfigError::CordTooShort)?;
        let (record, slots) = Slots::load(&mut hal);
        let now = hal.now_us();
        hal.set_enabled(false);
        Ok(Controller {
            machine: Machine::new(
                config.drive,
                f64::from(config.encoder_counts_per_rev),
                settings,
                record,
                now,
            ),
            slots,
            rx: Receiver::new(Timing::for_baud(config.baud)),
            config,
            hal,
            counters: Counters::default(),
            tx: [0; MAX_ADU],
            tx_len: 0,
            tx_pos: 0,
        })
    }

    /// One step of the main loop; see the module docs for the required rate.
    pub fn poll(&mut self) {
        let now = self.hal.now_us();
        let before = self.machine.record;
        self.end_frame(now);
        self.receive(now);
        let sensors = Sensors {
            estop: self.hal.estop_active(),
            home_closed: self.hal.home_closed(),
            tension_n: self.hal.tension_n(),
            encoder: self.hal.count(),
        };
        let out = self.machine.step(now, sensors);
        self.hal.set_enabled(out.enabled);
        self.hal.move_to(out.steps);
        if self.machine.record != before {
            self.slots.store(&mut self.hal, &self.machine.record);
        }
        self.transmit();
    }

    fn receive(&mut self, now: u64) {
        let mut chunk = [0u8; 32];
        let mut budget = READ_BUDGET;
        while budget > 0 {
            let uart = self.hal.uart();
            match embedded_io::ReadReady::read_ready(uart) {
                Ok(true) => {}
                Ok(false) => break,
                Err(_) => {
                    self.rx.discard(now);
                    break;
                }
            }
            let want = chunk.len().min(budget);
            match embedded_io::Read::read(uart, &mut chunk[..want]) {
                Ok(0) => break,
                Ok(n) => {
                    budget = budget.saturating_sub(n);
                    for &b in &chunk[..n.min(want)] {
                        self.end_frame(now);
                        self.rx.push(b, now);
                    }
                }
                Err(_) => {
                    self.rx.discard(now);
                    break;
                }
            }
        }
    }

    fn end_frame(&mut self, now: u64) {
        let mut frame = [0u8; MAX_ADU];
        let len = match self.rx.poll_end(now) {
            None => return,
            Some(Received::Gap) => {
                self.counters.bus_comm_error = self.counters.bus_comm_error.wrapping_add(1);
                return;
            }
            Some(Received::Overrun) => {
                self.counters.bus_char_overrun = self.counters.bus_char_overrun.wrapping_add(1);
                return;
            }
            Some(Received::Frame(bytes)) => {
                frame[..bytes.len()].copy_from_slice(bytes);
                bytes.len()
            }
        };
        self.handle_frame(&frame[..len], now);
    }

    fn handle_frame(&mut self, frame: &[u8], now: u64) {
        let c = &mut self.counters;
        let Ok(adu) = parse_adu(frame) else {
            c.bus_comm_error = c.bus_comm_error.wrapping_add(1);
            return;
        };
        c.bus_message = c.bus_message.wrapping_add(1);
        if adu.unit != self.config.unit_id && adu.unit != BROADCAST {
            return;
        }
        c.server_message = c.server_message.wrapping_add(1);
        self.machine.frame_received(now);
        let broadcast = adu.unit == BROADCAST;
        let mut out = [0u8; MAX_ADU];
        let result = Request::parse(adu.pdu).and_then(|req| {
            // A broadcast read has nobody to answer to: only writes are executed.
            if broadcast
                && matches!(
                    req,
                    Request::ReadHolding { .. }
                        | Request::ReadInput { .. }
                        | Request::ReadDeviceId { .. }
                )
            {
                return Ok(0);
            }
            server::execute(
                &mut self.machine,
                &mut self.counters,
                req,
                self.config.unit_id,
                now,
                &mut out,
            )
        });
        let c = &mut self.counters;
        if broadcast {
            c.server_no_response = c.server_no_response.wrapping_add(1);
            return;
        }
        let len = match result {
            Ok(len) => len,
            Err(exc) => {
                c.bus_exception = c.bus_exception.wrapping_add(1);
                if exc == Exception::ServerDeviceBusy {
                    c.server_busy = c.server_busy.wrapping_add(1);
                }
                let function = adu.pdu.first().copied().unwrap_or(0) & 0x7F;
                let resp = Response::Exception {
                    function,
                    code: exc.code(),
                };
                match resp.encode(self.config.unit_id, &mut out) {
                    Ok(len) => len,
                    Err(_) => return,
                }
            }
        };
        self.tx[..len].copy_from_slice(&out[..len]);
        self.tx_len = len;
        self.tx_pos = 0;
    }

    fn transmit(&mut self) {
        while self.tx_pos < self.tx_len {
            let uart = self.hal.uart();
            match embedded_io::WriteReady::write_ready(uart) {
                Ok(true) => {}
                _ => return,
            }
            match embedded_io::Write::write(uart, &self.tx[self.tx_pos..self.tx_len]) {
                Ok(0) | Err(_) => return,
                Ok(n) => self.tx_pos = (self.tx_pos + n).min(self.tx_len),
            }
        }
        if self.tx_len > 0 {
            let _ = embedded_io::Write::flush(self.hal.uart());
            self.tx_len = 0;
            self.tx_pos = 0;
        }
    }

    /// State machine state.
    pub fn state(&self) -> State {
        self.machine.state()
    }

    /// Latched fault code (`None` unless in `Fault`).
    pub fn fault(&self) -> FaultCode {
        self.machine.fault()
    }

    /// Serial-line diagnostic counters.
    pub fn counters(&self) -> Counters {
        self.counters
    }

    /// The configuration it runs with.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// Raw value of a register as the bus would read it now (for simulators and logs).
    pub fn register(&mut self, r: &Register) -> i32 {
        let now = self.hal.now_us();
        self.machine.read(r, now)
    }

    /// The HAL.
    pub fn hal(&self) -> &H {
        &self.hal
    }

    /// The HAL, mutably (a simulator injects faults through it).
    pub fn hal_mut(&mut self) -> &mut H {
        &mut self.hal
    }

    /// Power off: give the HAL back (its persistent storage survives into the next
    /// [`Controller::new`]).
    pub fn into_hal(self) -> H {
        self.hal
    }
}
