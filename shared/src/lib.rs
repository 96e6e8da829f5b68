//! no_std pieces shared by the host and the firmware.
#![no_std]
