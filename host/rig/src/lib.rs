//! The support rig: the plan it executes, its description, and the Modbus RTU client
//! that commands its winches and actuators (docs/architecture.md §5).

#![forbid(unsafe_code)]

pub mod applied;
pub mod bus;
pub mod client;
pub mod description;
#[cfg(any(test, feature = "fixtures"))]
pub mod fixtures;
pub mod layout;
pub mod monitor;
pub mod plan;
pub mod settings;
pub mod status;
pub mod validate;
