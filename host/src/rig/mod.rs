//! The support rig: the plan it executes, its description, and the Modbus RTU client
//! that commands its winches and actuators (design.md §5).

mod atomic;
pub mod plan;

pub use atomic::write_atomic;
