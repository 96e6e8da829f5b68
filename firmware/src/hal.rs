//! The hardware the controller drives, as small traits: a board support crate (or a
//! simulator such as `hil_sim`) implements them and passes itself to
//! [`Controller::new`](crate::Controller::new).
//!
//! Every method is non-blocking and infallible from the controller's point of view: a
//! sensor that cannot be read must report its safe value (e-stop active, tension
//! `f64::INFINITY`, end stop closed), which the controller turns into a fault.

pub use embedded_io;

/// Monotonic microsecond clock.
pub trait Clock {
    /// Microseconds since an arbitrary origin; never decreases.
    fn now_us(&mut self) -> u64;
}

/// Stepper driver with its own step generator: the controller commands absolute
/// positions, the driver emits step/dir pulses toward them (a timer interrupt on a
/// micro-controller). Positive microsteps wind the cord in (shorter paid-out length).
pub trait Stepper {
    /// Energize (true) or release (false) the driver. Released means no holding torque:
    /// the spool brake must hold the load.
    fn set_enabled(&mut self, enabled: bool);
    /// Drive toward this absolute microstep position from now on; positions count from
    /// where the generator was at power-up (0). Called every poll; the
    /// controller's profile keeps successive targets within one poll's travel.
    fn move_to(&mut self, microsteps: i64);
}

/// Incremental encoder on the drum (or motor) shaft.
pub trait Encoder {
    /// Count since power-up (arbitrary zero); positive = winding in.
    fn count(&mut self) -> i64;
}

/// Home end stop, closed when the cord is reeled in to the home position.
pub trait EndStop {
    /// Whether the switch is closed.
    fn home_closed(&mut self) -> bool;
}

/// Load cell in the cord path.
pub trait LoadCell {
    /// Cord tension in N (NaN or infinity when the sensor fails).
    fn tension_n(&mut self) -> f64;
}

/// The e-stop chain as seen by the controller (it is also hard-wired; see docs/protocol.md).
pub trait EStop {
    /// Whether the e-stop is active (chain open).
    fn estop_active(&mut self) -> bool;
}

/// Length of one persistent record slot in bytes.
pub const RECORD_LEN: usize = 22;

/// Number of record slots: the controller writes the older one and switches to it only
/// once it reads back whole, so a power cut during a write loses at most that write
/// (see [`persist`](crate::persist)).
pub const RECORD_SLOTS: usize = 2;

/// Non-volatile storage for the boot counter and fault history (two flash pages or
/// EEPROM areas, `slot` 0 and 1, each [`RECORD_LEN`] bytes).
pub trait Persist {
    /// Fill `record` with slot `slot` as stored; false when it holds nothing (blank).
    /// A torn write may leave any bytes: the controller checks them.
    fn load(&mut self, slot: usize, record: &mut [u8; RECORD_LEN]) -> bool;
    /// Store `record` in slot `slot` (called at boot and when a fault is latched, so
    /// rarely). A power cut may stop it after any bit.
    fn store(&mut self, slot: usize, record: &[u8; RECORD_LEN]);
}

/// A half-duplex RS-485 UART (the transceiver's direction pin is the implementation's
/// business), in embedded-io style: the controller reads only when
/// [`ReadReady`](embedded_io::ReadReady) says bytes are waiting and writes only what
/// [`WriteReady`](embedded_io::WriteReady) accepts, so neither ever blocks.
pub trait Uart:
    embedded_io::Read + embedded_io::ReadReady + embedded_io::Write + embedded_io::WriteReady
{
}

impl<T> Uart for T where
    T: embedded_io::Read + embedded_io::ReadReady + embedded_io::Write + embedded_io::WriteReady
{
}

/// Everything the controller needs from the board.
pub trait Hal: Clock + Stepper + Encoder + EndStop + LoadCell + EStop + Persist {
    /// The bus UART.
    type Uart: Uart;
    /// The bus UART.
    fn uart(&mut self) -> &mut Self::Uart;
}
