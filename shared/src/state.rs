//! The controller's state machine states, fault codes, commands and status bits as they
//! appear in registers. Both sides decode register values through these enums, never
//! through raw numbers.

/// Controller state, register [`STATE`](crate::registers::STATE).
///
/// `Boot → NeedsHoming → Homing → Ready → Armed → Moving → Holding`, and `Fault` from
/// anywhere (latched until [`Command::ClearFault`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    /// Power-up: persistent record loaded, boot counter incremented; lasts one poll.
    Boot = 0,
    /// Position unknown: only homing (and configuration) is accepted.
    NeedsHoming = 1,
    /// Reeling in at the homing velocity until the home end stop closes.
    Homing = 2,
    /// Homed and holding position; motion refused until armed.
    Ready = 3,
    /// Arming key accepted: a target write starts a move until the arming expires.
    Armed = 4,
    /// Executing a trapezoidal move (or a controlled stop) toward the target.
    Moving = 5,
    /// At the target, holding; a new target starts another move while armed.
    Holding = 6,
    /// A safety stop happened: the motor is stopped and the fault code latched.
    Fault = 7,
}

impl State {
    /// Every state, in register-value order.
    pub const ALL: [State; 8] = [
        State::Boot,
        State::NeedsHoming,
        State::Homing,
        State::Ready,
        State::Armed,
        State::Moving,
        State::Holding,
        State::Fault,
    ];

    /// The state for a register value, if it names one.
    pub fn from_u16(v: u16) -> Option<State> {
        State::ALL.get(usize::from(v)).copied()
    }

    /// The register value.
    pub fn as_u16(self) -> u16 {
        self as u16
    }

    /// Human-readable name (as in docs/protocol.md's state table).
    pub fn name(self) -> &'static str {
        match self {
            State::Boot => "Boot",
            State::NeedsHoming => "NeedsHoming",
            State::Homing => "Homing",
            State::Ready => "Ready",
            State::Armed => "Armed",
            State::Moving => "Moving",
            State::Holding => "Holding",
            State::Fault => "Fault",
        }
    }
}

/// Latched fault reason, register [`FAULT_CODE`](crate::registers::FAULT_CODE) and the
/// fault history.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FaultCode {
    /// No fault.
    None = 0,
    /// The e-stop input is active.
    EStop = 1,
    /// No valid frame for this unit within the watchdog timeout while the motor could move.
    CommLoss = 2,
    /// The measured length left the travel limits (by more than the stall tolerance)
    /// while the commanded length is inside them.
    TravelLimit = 3,
    /// The home end stop closed outside homing.
    EndStop = 4,
    /// The load cell read above the tension limit.
    OverTension = 5,
    /// Commanded and encoder position differ by more than the stall tolerance.
    Stall = 6,
    /// Homing travelled the whole configured span without reaching the end stop.
    HomingFailed = 7,
    /// The load cell read above the homing tension limit while homing: the cord being
    /// reeled in carries a load (homing it would lift the cast).
    HomingUnderLoad = 8,
}

impl FaultCode {
    /// Every fault code, in register-value order.
    pub const ALL: [FaultCode; 9] = [
        FaultCode::None,
        FaultCode::EStop,
        FaultCode::CommLoss,
        FaultCode::TravelLimit,
        FaultCode::EndStop,
        FaultCode::OverTension,
        FaultCode::Stall,
        FaultCode::HomingFailed,
        FaultCode::HomingUnderLoad,
    ];

    /// The fault for a register value, if it names one.
    pub fn from_u16(v: u16) -> Option<FaultCode> {
        FaultCode::ALL.get(usize::from(v)).copied()
    }

    /// The register value.
    pub fn as_u16(self) -> u16 {
        self as u16
    }

    /// Human-readable name (as in docs/protocol.md's fault table).
    pub fn name(self) -> &'static str {
        match self {
            FaultCode::None => "None",
            FaultCode::EStop => "EStop",
            FaultCode::CommLoss => "CommLoss",
            FaultCode::TravelLimit => "TravelLimit",
            FaultCode::EndStop => "EndStop",
            FaultCode::OverTension => "OverTension",
            FaultCode::Stall => "Stall",
            FaultCode::HomingFailed => "HomingFailed",
            FaultCode::HomingUnderLoad => "HomingUnderLoad",
        }
    }

    /// Whether the position can no longer be trusted after this fault, so that clearing
    /// it leads back to `NeedsHoming` instead of `Ready`.
    pub fn loses_position(self) -> bool {
        matches!(
            self,
            FaultCode::EStop
                | FaultCode::Stall
                | FaultCode::EndStop
                | FaultCode::HomingFailed
                | FaultCode::HomingUnderLoad
        )
    }
}

/// Values accepted by the [`COMMAND`](crate::registers::COMMAND) register.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Command {
    /// Start homing (from `NeedsHoming` or `Ready`, and only while the cord is not
    /// loaded beyond [`HOMING_TENSION_LIMIT`](crate::registers::HOMING_TENSION_LIMIT)).
    Home = 1,
    /// Controlled stop: `Moving → Holding`, `Homing → NeedsHoming`; harmless elsewhere.
    Stop = 2,
    /// Clear a latched fault whose cause is gone.
    ClearFault = 3,
    /// Give up the arming: `Armed`/`Holding → Ready`.
    Disarm = 4,
}

impl Command {
    /// The command for a register value, if it names one.
    pub fn from_u16(v: u16) -> Option<Command> {
        match v {
            1 => Some(Command::Home),
            2 => Some(Command::Stop),
            3 => Some(Command::ClearFault),
            4 => Some(Command::Disarm),
            _ => None,
        }
    }

    /// The register value.
    pub fn as_u16(self) -> u16 {
        self as u16
    }

    /// Human-readable name.
    pub fn name(self) -> &'static str {
        match self {
            Command::Home => "Home",
            Command::Stop => "Stop",
            Command::ClearFault => "ClearFault",
            Command::Disarm => "Disarm",
        }
    }
}

/// The value to write to [`ARM_KEY`](crate::registers::ARM_KEY) to arm. A fixed pattern
/// so that a stray or corrupted write of some other value cannot arm the motor.
pub const ARM_KEY_VALUE: u16 = 0xA55A;

/// Bits of the [`STATUS_FLAGS`](crate::registers::STATUS_FLAGS) register.
pub mod status {
    /// The position is referenced (homing completed since boot or the last
    /// position-losing fault).
    pub const HOMED: u16 = 1 << 0;
    /// The home end stop input is closed.
    pub const END_STOP: u16 = 1 << 1;
    /// The e-stop input is active.
    pub const ESTOP: u16 = 1 << 2;
    /// The commanded velocity is non-zero.
    pub const IN_MOTION: u16 = 1 << 3;
    /// The motor driver is enabled.
    pub const DRIVER_ENABLED: u16 = 1 << 4;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn enum_values_round_trip() {
        for s in State::ALL {
            assert_eq!(State::from_u16(s.as_u16()), Some(s));
        }
        for f in FaultCode::ALL {
            assert_eq!(FaultCode::from_u16(f.as_u16()), Some(f));
        }
        for c in [
            Command::Home,
            Command::Stop,
            Command::ClearFault,
            Command::Disarm,
        ] {
            assert_eq!(Command::from_u16(c.as_u16()), Some(c));
        }
        assert_eq!(State::from_u16(8), None);
        assert_eq!(FaultCode::from_u16(9), None);
        assert_eq!(Command::from_u16(0), None);
        assert_eq!(Command::from_u16(5), None);
    }
}
