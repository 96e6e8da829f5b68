//! The map itself: one constant per register, and the table of all of them.

use super::{Access, Kind, Register, Unit};

const U16_MAX: i32 = u16::MAX as i32;

const fn ro(addr: u16, name: &'static str, kind: Kind, unit: Unit, doc: &'static str) -> Register {
    let (min, max) = match kind {
        Kind::U16 => (0, U16_MAX),
        Kind::I32 => (i32::MIN, i32::MAX),
    };
    Register {
        addr,
        name,
        kind,
        unit,
        access: Access::ReadOnly,
        min,
        max,
        default: 0,
        doc,
    }
}

#[allow(clippy::too_many_arguments)]
const fn rw(
    addr: u16,
    name: &'static str,
    kind: Kind,
    unit: Unit,
    min: i32,
    max: i32,
    default: i32,
    doc: &'static str,
) -> Register {
    Register {
        addr,
        name,
        kind,
        unit,
        access: Access::ReadWrite,
        min,
        max,
        default,
        doc,
    }
}

use Kind::{I32, U16};

/// Protocol revision of this map; the host refuses a controller with another one.
pub const PROTOCOL_VERSION: Register = ro(
    0x0000,
    "PROTOCOL_VERSION",
    U16,
    Unit::None,
    "Register-map revision (currently 2); the host refuses to drive any other.",
);
/// Firmware version.
pub const FIRMWARE_VERSION: Register = ro(
    0x0001,
    "FIRMWARE_VERSION",
    U16,
    Unit::None,
    "Firmware version, major in the high byte, minor in the low byte.",
);
/// State machine state.
pub const STATE: Register = ro(
    0x0002,
    "STATE",
    U16,
    Unit::None,
    "State machine state (table below). Motion happens only in Homing and Moving, and in Fault while a controlled stop runs out.",
);
/// Latched fault.
pub const FAULT_CODE: Register = ro(
    0x0003,
    "FAULT_CODE",
    U16,
    Unit::None,
    "Latched fault code (table below), 0 when none; stays until COMMAND = ClearFault.",
);
/// Status bits.
pub const STATUS_FLAGS: Register = ro(
    0x0004,
    "STATUS_FLAGS",
    U16,
    Unit::None,
    "Bits: 0 homed, 1 end stop closed, 2 e-stop active, 3 in motion, 4 driver enabled.",
);
/// Boot counter.
pub const BOOT_COUNT: Register = ro(0x0005, "BOOT_COUNT", U16, Unit::None, "Power-ups since manufacture (persistent, wraps); a change tells the host the controller rebooted and lost its homing and settings.");
/// Uptime.
pub const UPTIME: Register = ro(0x0006, "UPTIME", I32, Unit::Second, "Time since this boot.");
/// Commanded length.
pub const CURRENT_LENGTH: Register = ro(
    0x0008,
    "CURRENT_LENGTH",
    I32,
    Unit::Micrometre,
    "Paid-out cord length the profile commands now (valid once homed).",
);
/// Measured length.
pub const MEASURED_LENGTH: Register = ro(0x000A, "MEASURED_LENGTH", I32, Unit::Micrometre, "Paid-out cord length from the encoder (valid once homed); differs from CURRENT_LENGTH by more than STALL_TOLERANCE → Stall fault.");
/// Commanded velocity.
pub const CURRENT_VELOCITY: Register = ro(
    0x000C,
    "CURRENT_VELOCITY",
    I32,
    Unit::MicrometrePerSecond,
    "Commanded rate of change of the paid-out length (positive = paying out).",
);
/// Tension.
pub const TENSION: Register = ro(
    0x000E,
    "TENSION",
    I32,
    Unit::Millinewton,
    "Cord tension from the load cell; above TENSION_LIMIT → OverTension fault.",
);
/// Arming time left.
pub const ARM_REMAINING: Register = ro(
    0x0010,
    "ARM_REMAINING",
    U16,
    Unit::Millisecond,
    "Time until the arming expires (0 when not armed).",
);
/// Most recent fault.
pub const FAULT_HISTORY_0: Register = ro(
    0x0011,
    "FAULT_HISTORY_0",
    U16,
    Unit::None,
    "Most recent fault code (persistent across power cycles).",
);
/// Fault history entry 1.
pub const FAULT_HISTORY_1: Register = ro(
    0x0012,
    "FAULT_HISTORY_1",
    U16,
    Unit::None,
    "Second most recent fault code.",
);
/// Fault history entry 2.
pub const FAULT_HISTORY_2: Register = ro(
    0x0013,
    "FAULT_HISTORY_2",
    U16,
    Unit::None,
    "Third most recent fault code.",
);
/// Fault history entry 3.
pub const FAULT_HISTORY_3: Register = ro(
    0x0014,
    "FAULT_HISTORY_3",
    U16,
    Unit::None,
    "Fourth most recent fault code.",
);
/// Fault history entry 4.
pub const FAULT_HISTORY_4: Register = ro(
    0x0015,
    "FAULT_HISTORY_4",
    U16,
    Unit::None,
    "Fifth most recent fault code.",
);
/// Fault history entry 5.
pub const FAULT_HISTORY_5: Register = ro(
    0x0016,
    "FAULT_HISTORY_5",
    U16,
    Unit::None,
    "Sixth most recent fault code.",
);
/// Fault history entry 6.
pub const FAULT_HISTORY_6: Register = ro(
    0x0017,
    "FAULT_HISTORY_6",
    U16,
    Unit::None,
    "Seventh most recent fault code.",
);
/// Oldest fault kept.
pub const FAULT_HISTORY_7: Register = ro(
    0x0018,
    "FAULT_HISTORY_7",
    U16,
    Unit::None,
    "Eighth most recent fault code (oldest kept).",
);

/// Plan id.
pub const PLAN_ID: Register = rw(0x0100, "PLAN_ID", I32, Unit::None, i32::MIN, i32::MAX, 0, "Identifier of the loaded plan, written by the host and read back to confirm which plan this controller runs; reset to 0 at boot.");
/// Velocity limit.
pub const MAX_VELOCITY: Register = rw(
    0x0102,
    "MAX_VELOCITY",
    I32,
    Unit::MicrometrePerSecond,
    1,
    500_000,
    20_000,
    "Cruise speed of moves.",
);
/// Acceleration limit.
pub const MAX_ACCEL: Register = rw(
    0x0104,
    "MAX_ACCEL",
    I32,
    Unit::MicrometrePerSecond2,
    1,
    5_000_000,
    50_000,
    "Acceleration and deceleration of moves.",
);
/// Stop deceleration.
pub const STOP_DECEL: Register = rw(0x0106, "STOP_DECEL", I32, Unit::MicrometrePerSecond2, 1, 10_000_000, 100_000, "Deceleration of controlled (safety) stops: a stop from speed v is at rest within v / STOP_DECEL after detection.");
/// Tension limit.
pub const TENSION_LIMIT: Register = rw(
    0x0108,
    "TENSION_LIMIT",
    I32,
    Unit::Millinewton,
    1,
    10_000_000,
    200_000,
    "Over-tension threshold: TENSION above it stops the motor and latches OverTension.",
);
/// Short travel limit.
pub const TRAVEL_MIN: Register = rw(
    0x010A,
    "TRAVEL_MIN",
    I32,
    Unit::Micrometre,
    0,
    i32::MAX,
    100_000,
    "Shortest allowed target; must exceed HOME_LENGTH.",
);
/// Long travel limit.
pub const TRAVEL_MAX: Register = rw(
    0x010C,
    "TRAVEL_MAX",
    I32,
    Unit::Micrometre,
    0,
    i32::MAX,
    2_000_000,
    "Longest allowed target; must exceed TRAVEL_MIN and fit the cord on the spool (boots as 2 m or the cord length if shorter).",
);
/// Length at the home switch.
pub const HOME_LENGTH: Register = rw(
    0x010E,
    "HOME_LENGTH",
    I32,
    Unit::Micrometre,
    0,
    i32::MAX,
    50_000,
    "Paid-out length at which the home end stop closes; homing sets the position to it.",
);
/// Homing speed.
pub const HOMING_VELOCITY: Register = rw(
    0x0110,
    "HOMING_VELOCITY",
    I32,
    Unit::MicrometrePerSecond,
    1,
    100_000,
    5_000,
    "Reel-in speed while homing; homing stops at once on the end stop, so keep it slow.",
);
/// Stall tolerance.
pub const STALL_TOLERANCE: Register = rw(0x0112, "STALL_TOLERANCE", I32, Unit::Micrometre, 1, 1_000_000, 2_000, "Largest allowed |CURRENT_LENGTH − MEASURED_LENGTH|; beyond it → Stall fault; also the allowance of the travel-limit check.");
/// Watchdog timeout.
pub const WATCHDOG_TIMEOUT: Register = rw(0x0114, "WATCHDOG_TIMEOUT", U16, Unit::Millisecond, 50, 60_000, 1_000, "Comm-loss watchdog: in Homing, Armed, Moving and Holding, no valid frame for this unit (or broadcast) for this long → controlled stop and CommLoss fault.");
/// Arming duration.
pub const ARM_TIMEOUT: Register = rw(0x0115, "ARM_TIMEOUT", U16, Unit::Millisecond, 100, 60_000, 10_000, "How long an arming (or the end of a move) stays valid without a new target before the state falls back to Ready.");
/// Homing interlock.
pub const HOMING_TENSION_LIMIT: Register = rw(0x0116, "HOMING_TENSION_LIMIT", I32, Unit::Millinewton, 1, 10_000_000, 2_000, "Homing interlock: homing reels the cord in to its end stop, which on a loaded cord lifts what hangs on it, so COMMAND = Home is refused (exception 04) while TENSION is above this, and a homing move whose TENSION rises above it stops at once and latches HomingUnderLoad. At most TENSION_LIMIT.");
/// Command.
pub const COMMAND: Register = rw(0x0118, "COMMAND", U16, Unit::None, 0, 4, 0, "Write 1 Home, 2 Stop, 3 ClearFault, 4 Disarm (0 does nothing); reads 0. A command the state forbids gets exception 04 (06 while a motion is in progress).");
/// Arming key.
pub const ARM_KEY: Register = rw(
    0x0119,
    "ARM_KEY",
    U16,
    Unit::None,
    0,
    U16_MAX,
    0,
    "Write 0xA55A in Ready to arm (other values: exception 03); reads 0.",
);
/// Target length.
pub const TARGET_LENGTH: Register = rw(0x011A, "TARGET_LENGTH", I32, Unit::Micrometre, 0, i32::MAX, 0, "Writing it while Armed or Holding starts a move there (TRAVEL_MIN..=TRAVEL_MAX, else exception 03); otherwise exception 04 (06 while moving). Reads the last accepted target.");

/// The whole map, in address order.
pub const REGISTERS: &[Register] = &[
    PROTOCOL_VERSION,
    FIRMWARE_VERSION,
    STATE,
    FAULT_CODE,
    STATUS_FLAGS,
    BOOT_COUNT,
    UPTIME,
    CURRENT_LENGTH,
    MEASURED_LENGTH,
    CURRENT_VELOCITY,
    TENSION,
    ARM_REMAINING,
    FAULT_HISTORY_0,
    FAULT_HISTORY_1,
    FAULT_HISTORY_2,
    FAULT_HISTORY_3,
    FAULT_HISTORY_4,
    FAULT_HISTORY_5,
    FAULT_HISTORY_6,
    FAULT_HISTORY_7,
    PLAN_ID,
    MAX_VELOCITY,
    MAX_ACCEL,
    STOP_DECEL,
    TENSION_LIMIT,
    TRAVEL_MIN,
    TRAVEL_MAX,
    HOME_LENGTH,
    HOMING_VELOCITY,
    STALL_TOLERANCE,
    WATCHDOG_TIMEOUT,
    ARM_TIMEOUT,
    HOMING_TENSION_LIMIT,
    COMMAND,
    ARM_KEY,
    TARGET_LENGTH,
];

/// The value of [`PROTOCOL_VERSION`] this crate speaks.
pub const PROTOCOL_REVISION: u16 = 2;

/// The fault-history registers, most recent first.
pub const FAULT_HISTORY: [Register; 8] = [
    FAULT_HISTORY_0,
    FAULT_HISTORY_1,
    FAULT_HISTORY_2,
    FAULT_HISTORY_3,
    FAULT_HISTORY_4,
    FAULT_HISTORY_5,
    FAULT_HISTORY_6,
    FAULT_HISTORY_7,
];
