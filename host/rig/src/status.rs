//! A controller's status as one read of the status block (`PROTOCOL_VERSION` ..=
//! `FAULT_HISTORY_7`), decoded through the shared register map into SI values.

use formwork_shared::registers::{self as reg, Kind, Register};
use formwork_shared::state::{status, FaultCode, State};
use serde::Serialize;

/// The first and last register of the status block.
pub const STATUS_FIRST: Register = reg::PROTOCOL_VERSION;
/// The last register of the status block.
pub const STATUS_LAST: Register = reg::FAULT_HISTORY_7;
/// The first register of the configuration block.
pub const CONFIG_FIRST: Register = reg::PLAN_ID;
/// The last register of the configuration block.
pub const CONFIG_LAST: Register = reg::HOMING_TENSION_LIMIT;

/// Raw register values of a block that starts at `base`.
pub struct Block<'a> {
    base: u16,
    words: &'a [u16],
}

impl<'a> Block<'a> {
    /// A block read from `base`.
    pub fn new(base: &Register, words: &'a [u16]) -> Self {
        Self {
            base: base.addr,
            words,
        }
    }

    /// The raw value of `r` (0 when `r` lies outside the block).
    pub fn raw(&self, r: &Register) -> i32 {
        let at = |a: u16| {
            a.checked_sub(self.base)
                .and_then(|i| self.words.get(usize::from(i)).copied())
                .unwrap_or(0)
        };
        match r.kind {
            Kind::U16 => i32::from(at(r.addr)),
            Kind::I32 => reg::words_to_i32([at(r.addr), at(r.addr + 1)]),
        }
    }

    /// The SI value of `r`.
    pub fn si(&self, r: &Register) -> f64 {
        r.to_si(self.raw(r))
    }
}

/// One controller's status (SI units).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DeviceStatus {
    /// Register-map revision the controller speaks.
    pub protocol: u16,
    /// Firmware version, major.minor.
    pub firmware: String,
    /// State name (`"Unknown(n)"` for a value the map does not name).
    pub state: String,
    /// Latched fault name (`"None"` when there is none).
    pub fault: String,
    /// Raw status bits (see `formwork_shared::state::status`).
    pub flags: u16,
    /// Power-ups counted by the controller.
    pub boot_count: u16,
    /// Time since this boot, s.
    pub uptime_s: f64,
    /// Commanded paid-out length, m.
    pub commanded_length_m: f64,
    /// Encoder-measured paid-out length, m.
    pub measured_length_m: f64,
    /// Commanded velocity, m/s.
    pub velocity_m_s: f64,
    /// Cord tension, N.
    pub tension_n: f64,
    /// Arming time left, s.
    pub arm_remaining_s: f64,
    /// Fault history, most recent first, names (empty slots left out).
    pub fault_history: Vec<String>,
    #[serde(skip)]
    state_raw: u16,
    #[serde(skip)]
    fault_raw: u16,
}

fn fault_name(v: u16) -> String {
    FaultCode::from_u16(v).map_or_else(|| format!("Unknown({v})"), |f| f.name().to_string())
}

impl DeviceStatus {
    /// Decode the status block words.
    pub fn decode(words: &[u16]) -> Self {
        let b = Block::new(&STATUS_FIRST, words);
        let raw16 = |r: &Register| b.raw(r) as u16;
        let fw = raw16(&reg::FIRMWARE_VERSION);
        let state_raw = raw16(&reg::STATE);
        let fault_raw = raw16(&reg::FAULT_CODE);
        Self {
            protocol: raw16(&reg::PROTOCOL_VERSION),
            firmware: format!("{}.{}", fw >> 8, fw & 0xFF),
            state: State::from_u16(state_raw)
                .map_or_else(|| format!("Unknown({state_raw})"), |s| s.name().to_string()),
            fault: fault_name(fault_raw),
            flags: raw16(&reg::STATUS_FLAGS),
            boot_count: raw16(&reg::BOOT_COUNT),
            uptime_s: b.si(&reg::UPTIME),
            commanded_length_m: b.si(&reg::CURRENT_LENGTH),
            measured_length_m: b.si(&reg::MEASURED_LENGTH),
            velocity_m_s: b.si(&reg::CURRENT_VELOCITY),
            tension_n: b.si(&reg::TENSION),
            arm_remaining_s: b.si(&reg::ARM_REMAINING),
            fault_history: reg::FAULT_HISTORY
                .iter()
                .map(raw16)
                .filter(|&v| v != 0)
                .map(fault_name)
                .collect(),
            state_raw,
            fault_raw,
        }
    }

    /// The state, if the map names it.
    pub fn state(&self) -> Option<State> {
        State::from_u16(self.state_raw)
    }

    /// The latched fault, if the map names it.
    pub fn fault_code(&self) -> Option<FaultCode> {
        FaultCode::from_u16(self.fault_raw)
    }

    /// Whether the controller is in `Fault`.
    pub fn is_faulted(&self) -> bool {
        self.state() == Some(State::Fault)
    }

    /// Whether the position is referenced.
    pub fn homed(&self) -> bool {
        self.flags & status::HOMED != 0
    }

    /// Whether the motor is commanded to move.
    pub fn in_motion(&self) -> bool {
        self.flags & status::IN_MOTION != 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn status_block_decodes_through_the_map() {
        let n = usize::from(STATUS_LAST.last_addr() - STATUS_FIRST.addr + 1);
        let mut words = vec![0u16; n];
        let mut put = |r: &Register, raw: i32| {
            let i = usize::from(r.addr - STATUS_FIRST.addr);
            match r.kind {
                Kind::U16 => words[i] = raw as u16,
                Kind::I32 => words[i..i + 2].copy_from_slice(&reg::i32_to_words(raw)),
            }
        };
        put(&reg::PROTOCOL_VERSION, 2);
        put(&reg::FIRMWARE_VERSION, 0x0102);
        put(&reg::STATE, State::Holding.as_u16().into());
        put(&reg::STATUS_FLAGS, status::HOMED.into());
        put(&reg::BOOT_COUNT, 7);
        put(&reg::MEASURED_LENGTH, 612_345);
        put(&reg::CURRENT_VELOCITY, -20_000);
        put(&reg::TENSION, 12_500);
        put(
            &reg::FAULT_HISTORY_0,
            FaultCode::OverTension.as_u16().into(),
        );
        put(&reg::FAULT_HISTORY_1, FaultCode::CommLoss.as_u16().into());
        let s = DeviceStatus::decode(&words);
        assert_eq!(s.state(), Some(State::Holding));
        assert_eq!(s.firmware, "1.2");
        assert!(s.homed() && !s.in_motion() && !s.is_faulted());
        assert_eq!(s.boot_count, 7);
        assert!((s.measured_length_m - 0.612345).abs() < 1e-12);
        assert!((s.velocity_m_s + 0.02).abs() < 1e-12);
        assert!((s.tension_n - 12.5).abs() < 1e-12);
        assert_eq!(s.fault_history, ["OverTension", "CommLoss"]);
    }

    #[test]
    fn unknown_codes_are_named_not_trusted() {
        let n = usize::from(STATUS_LAST.last_addr() - STATUS_FIRST.addr + 1);
        let mut words = vec![0u16; n];
        words[usize::from(reg::STATE.addr)] = 99;
        let s = DeviceStatus::decode(&words);
        assert_eq!(s.state, "Unknown(99)");
        assert_eq!(s.state(), None);
    }
}
