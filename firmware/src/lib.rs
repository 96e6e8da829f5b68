//! The winch / actuator controller.
#![no_std]
