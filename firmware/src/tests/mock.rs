//! A mock board: a UART with byte queues, a clock the test advances, a stepper whose
//! position follows its command (unless stalled), an encoder on it, a home switch at a
//! physical cord length, a load cell, an e-stop and a persistent record.

use crate::hal::{self, RECORD_LEN, RECORD_SLOTS};
use crate::{Config, Controller};
use formwork_shared::frame::{parse_adu, Request, MAX_ADU};
use formwork_shared::registers::{self as reg, i32_to_words, words_to_i32, Kind, Register};
use formwork_shared::spool::{Drive, Spool};
use formwork_shared::state::{Command, State, ARM_KEY_VALUE};
use std::collections::VecDeque;
use std::vec::Vec;

pub const UNIT: u8 = 5;
pub const STEPS_PER_REV: u32 = 3200;
pub const COUNTS_PER_REV: u32 = 4096;
/// Tension of an unloaded cord (N), below the default homing tension limit.
pub const UNLOADED_N: f64 = 0.5;

#[derive(Debug, Default)]
pub struct MockUart {
    pub rx: VecDeque<u8>,
    pub tx: Vec<u8>,
}

impl embedded_io::ErrorType for MockUart {
    type Error = embedded_io::ErrorKind;
}

impl embedded_io::Read for MockUart {
    fn read(&mut self, buf: &mut [u8]) -> Result<usize, Self::Error> {
        let n = buf.len().min(self.rx.len());
        for slot in &mut buf[..n] {
            *slot = self.rx.pop_front().unwrap_or(0);
        }
        Ok(n)
    }
}

impl embedded_io::ReadReady for MockUart {
    fn read_ready(&mut self) -> Result<bool, Self::Error> {
        Ok(!self.rx.is_empty())
    }
}

impl embedded_io::Write for MockUart {
    fn write(&mut self, buf: &[u8]) -> Result<usize, Self::Error> {
        self.tx.extend_from_slice(buf);
        Ok(buf.len())
    }

    fn flush(&mut self) -> Result<(), Self::Error> {
        Ok(())
    }
}

impl embedded_io::WriteReady for MockUart {
    fn write_ready(&mut self) -> Result<bool, Self::Error> {
        Ok(true)
    }
}

pub struct MockHal {
    pub now_us: u64,
    pub uart: MockUart,
    pub spool: Spool,
    /// Drum turns wound when the stepper counter was 0 (unknown to the controller).
    pub turns_at_zero: f64,
    pub motor_steps: i64,
    pub commanded_steps: i64,
    pub enabled: bool,
    pub stalled: bool,
    pub encoder_offset: i64,
    /// Physical paid-out length at which the home switch closes (m).
    pub switch_length: f64,
    pub switch_stuck_open: bool,
    pub switch_forced_closed: bool,
    pub tension_n: f64,
    pub estop: bool,
    pub flash: [Option<[u8; RECORD_LEN]>; RECORD_SLOTS],
    pub stores: usize,
}

impl MockHal {
    pub fn new() -> MockHal {
        MockHal {
            now_us: 1_000,
            uart: MockUart::default(),
            spool: spool(),
            turns_at_zero: spool().turns_for_paid_out(0.1).unwrap(),
            motor_steps: 0,
            commanded_steps: 0,
            enabled: false,
            stalled: false,
            encoder_offset: 12_345,
            switch_length: 0.05,
            switch_stuck_open: false,
            switch_forced_closed: false,
            tension_n: UNLOADED_N,
            estop: false,
            flash: [None; RECORD_SLOTS],
            stores: 0,
        }
    }

    /// Power off and on: the clock runs on, the step counter restarts at 0 where the
    /// drum is, the encoder restarts at an arbitrary count; flash survives.
    pub fn power_cycle(&mut self) {
        self.turns_at_zero += self.motor_steps as f64 / f64::from(STEPS_PER_REV);
        self.motor_steps = 0;
        self.commanded_steps = 0;
        self.enabled = false;
        self.encoder_offset = -777;
        self.now_us += 5_000_000;
        self.uart = MockUart::default();
    }

    /// Physical paid-out length (m).
    pub fn length(&self) -> f64 {
        self.spool
            .paid_out(self.turns_at_zero + self.motor_steps as f64 / f64::from(STEPS_PER_REV))
    }
}

pub fn spool() -> Spool {
    Spool::new(0.02, 0.03, 0.002, 10.0).unwrap()
}

pub fn config(baud: u32) -> Config {
    Config {
        unit_id: UNIT,
        baud,
        drive: Drive::new(spool(), STEPS_PER_REV).unwrap(),
        encoder_counts_per_rev: COUNTS_PER_REV,
    }
}

impl hal::Clock for MockHal {
    fn now_us(&mut self) -> u64 {
        self.now_us
    }
}

impl hal::Stepper for MockHal {
    fn set_enabled(&mut self, enabled: bool) {
        self.enabled = enabled;
    }

    fn move_to(&mut self, microsteps: i64) {
        self.commanded_steps = microsteps;
        if self.enabled && !self.stalled {
            self.motor_steps = microsteps;
        }
    }
}

impl hal::Encoder for MockHal {
    fn count(&mut self) -> i64 {
        let counts = self.motor_steps as f64 * f64::from(COUNTS_PER_REV) / f64::from(STEPS_PER_REV);
        self.encoder_offset.wrapping_add(counts.round() as i64)
    }
}

impl hal::EndStop for MockHal {
    fn home_closed(&mut self) -> bool {
        self.switch_forced_closed
            || (!self.switch_stuck_open && self.length() <= self.switch_length)
    }
}

impl hal::LoadCell for MockHal {
    fn tension_n(&mut self) -> f64 {
        self.tension_n
    }
}

impl hal::EStop for MockHal {
    fn estop_active(&mut self) -> bool {
        self.estop
    }
}

impl hal::Persist for MockHal {
    fn load(&mut self, slot: usize, record: &mut [u8; RECORD_LEN]) -> bool {
        match self.flash[slot] {
            Some(bytes) => {
                *record = bytes;
                true
            }
            None => false,
        }
    }

    fn store(&mut self, slot: usize, record: &[u8; RECORD_LEN]) {
        self.flash[slot] = Some(*record);
        self.stores += 1;
    }
}

impl hal::Hal for MockHal {
    type Uart = MockUart;

    fn uart(&mut self) -> &mut MockUart {
        &mut self.uart
    }
}

/// A controller on a mock board plus a host that talks to it with wire timing.
pub struct Rig {
    pub ctl: Controller<MockHal>,
    pub baud: u32,
    /// Poll period (µs) while time passes.
    pub tick_us: u64,
}

impl Rig {
    pub fn new(baud: u32) -> Rig {
        Rig::with_hal(MockHal::new(), baud)
    }

    pub fn with_hal(hal: MockHal, baud: u32) -> Rig {
        let mut rig = Rig {
            ctl: Controller::new(hal, config(baud)).unwrap(),
            baud,
            tick_us: 100,
        };
        rig.ctl.poll();
        rig
    }

    pub fn hal(&mut self) -> &mut MockHal {
        self.ctl.hal_mut()
    }

    pub fn now(&mut self) -> u64 {
        self.hal().now_us
    }

    /// Character time on the wire (µs), 11 bits.
    pub fn char_us(&self) -> u64 {
        11_000_000 / u64::from(self.baud)
    }

    /// Let `us` pass, polling every tick.
    pub fn run(&mut self, us: u64) {
        let end = self.now() + us;
        while self.now() < end {
            let step = self.tick_us.min(end - self.now());
            self.hal().now_us += step;
            self.ctl.poll();
        }
    }

    /// Put bytes on the wire one character time apart (plus `extra_gap_us` before byte
    /// `gap_at`), polling after each; then wait up to 20 ms for a reply.
    pub fn send_raw_with_gap(&mut self, bytes: &[u8], gap_at: usize, extra_gap_us: u64) -> Vec<u8> {
        let char_us = self.char_us();
        for (i, &b) in bytes.iter().enumerate() {
            if i == gap_at {
                self.hal().now_us += extra_gap_us;
                self.ctl.poll();
            }
            self.hal().uart.rx.push_back(b);
            self.hal().now_us += char_us;
            self.ctl.poll();
        }
        let deadline = self.now() + 20_000;
        while self.hal().uart.tx.is_empty() && self.now() < deadline {
            self.hal().now_us += self.tick_us;
            self.ctl.poll();
        }
        // Let the line settle so the next request starts after t3.5.
        self.run(5_000);
        core::mem::take(&mut self.hal().uart.tx)
    }

    pub fn send_raw(&mut self, bytes: &[u8]) -> Vec<u8> {
        self.send_raw_with_gap(bytes, usize::MAX, 0)
    }

    pub fn transact(&mut self, unit: u8, req: &Request<'_>) -> Vec<u8> {
        let mut buf = [0u8; MAX_ADU];
        let n = req.encode(unit, &mut buf).unwrap();
        self.send_raw(&buf[..n])
    }

    /// The reply's PDU, checking its CRC and unit.
    pub fn call(&mut self, req: &Request<'_>) -> Vec<u8> {
        let reply = self.transact(UNIT, req);
        let adu = parse_adu(&reply).expect("a valid reply frame");
        assert_eq!(adu.unit, UNIT);
        adu.pdu.to_vec()
    }

    pub fn read(&mut self, r: &Register) -> i32 {
        let pdu = self.call(&Request::ReadHolding {
            addr: r.addr,
            count: r.kind.words(),
        });
        assert_eq!(pdu[0], 0x03, "exception {pdu:02X?} reading {}", r.name);
        let w = |i: usize| u16::from_be_bytes([pdu[2 + 2 * i], pdu[3 + 2 * i]]);
        match r.kind {
            Kind::U16 => i32::from(w(0)),
            Kind::I32 => words_to_i32([w(0), w(1)]),
        }
    }

    pub fn state(&mut self) -> State {
        State::from_u16(self.read(&reg::STATE) as u16).unwrap()
    }

    /// Write a register; `Err(exception code)` when refused.
    pub fn write(&mut self, r: &Register, value: i32) -> Result<(), u8> {
        let pdu = match r.kind {
            Kind::U16 => self.call(&Request::WriteSingle {
                addr: r.addr,
                value: value as u16,
            }),
            Kind::I32 => {
                let words = i32_to_words(value);
                self.call(&Request::WriteMultiple {
                    addr: r.addr,
                    values: formwork_shared::frame::Words::Values(&words),
                })
            }
        };
        if pdu[0] & 0x80 != 0 {
            Err(pdu[1])
        } else {
            Ok(())
        }
    }

    pub fn command(&mut self, c: Command) -> Result<(), u8> {
        self.write(&reg::COMMAND, i32::from(c.as_u16()))
    }

    /// Home and wait for Ready.
    pub fn home(&mut self) {
        self.command(Command::Home).unwrap();
        for _ in 0..400 {
            if self.state() != State::Homing {
                break;
            }
            self.run(50_000);
        }
        assert_eq!(self.state(), State::Ready);
    }

    pub fn arm(&mut self) {
        self.write(&reg::ARM_KEY, i32::from(ARM_KEY_VALUE)).unwrap();
        assert_eq!(self.state(), State::Armed);
    }

    /// Homed, armed, with the default settings.
    pub fn armed(baud: u32) -> Rig {
        let mut rig = Rig::new(baud);
        rig.home();
        rig.arm();
        rig
    }

    /// Homed, armed, watchdog at its longest, cruising toward 1 m at 20 mm/s.
    pub fn cruising() -> Rig {
        let mut rig = Rig::new(115_200);
        rig.write(&reg::WATCHDOG_TIMEOUT, 60_000).unwrap();
        rig.home();
        rig.arm();
        rig.write(&reg::TARGET_LENGTH, 1_000_000).unwrap();
        rig.run_polled(3_000_000, 500_000);
        assert_eq!(rig.read(&reg::CURRENT_VELOCITY), 20_000);
        rig
    }

    /// Poll tick by tick until a fault latches (at most `limit_us`); returns the time.
    pub fn run_until_fault(&mut self, limit_us: u64) -> u64 {
        let end = self.now() + limit_us;
        while self.ctl.fault() == formwork_shared::state::FaultCode::None && self.now() < end {
            self.hal().now_us += self.tick_us;
            self.ctl.poll();
        }
        self.now()
    }

    /// Let time pass while the host keeps polling STATE every `period_us`.
    pub fn run_polled(&mut self, us: u64, period_us: u64) {
        let end = self.now() + us;
        while self.now() < end {
            self.read(&reg::STATE);
            let left = end.saturating_sub(self.now());
            self.run(period_us.min(left));
        }
    }
}
