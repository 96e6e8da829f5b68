//! The winch / actuator controller: a Modbus RTU server on RS-485 that drives one spool
//! and keeps it safe by itself.
//!
//! - [`hal`]: the hardware traits a board (or `hil_sim`) implements.
//! - [`Controller`]: poll it; it serves the register map of
//!   [`formwork_shared::registers`], runs the state machine
//!   (`Boot → NeedsHoming → Homing → Ready → Armed → Moving → Holding`, latched `Fault`)
//!   and stops on e-stop, comm loss, travel limits, end stop, over-tension and stall.
//!
//! `#![no_std]`, no allocation, no panic on any input (bytes, sensor values, clock).
//! The protocol is written down in `docs/protocol.md`.
#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

#[cfg(test)]
extern crate std;

mod controller;
pub mod hal;
mod machine;
pub mod persist;
pub mod rtu;
mod server;
mod settings;
#[cfg(test)]
mod tests;

pub use controller::{Config, ConfigError, Controller};
pub use hal::Hal;
pub use machine::FIRMWARE_VERSION;
pub use settings::Settings;
