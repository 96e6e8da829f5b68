//! The support rig: the plan it executes, its description, and the Modbus RTU client
//! that commands its winches and actuators (design.md §5).

pub mod bus;
pub mod client;
pub mod description;
pub mod layout;
pub mod monitor;
pub mod plan;
pub mod settings;
pub mod status;
#[cfg(test)]
mod testkit;
pub mod validate;
