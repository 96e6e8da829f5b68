//! no_std pieces shared by the host and the firmware: the register map (the single source
//! of truth of the protocol), Modbus RTU frames with CRC-16/MODBUS, the state and fault
//! codes, spool kinematics with layer build-up and the trapezoidal motion profile.
//!
//! No allocation, no panics on any input; SI units (m, m/s, m/s², N, s) everywhere except
//! in register values, whose fixed-point units the [`registers`] table states.
#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

#[cfg(test)]
extern crate std;

pub mod crc;
pub mod frame;
pub mod profile;
pub mod registers;
pub mod spool;
pub mod state;
