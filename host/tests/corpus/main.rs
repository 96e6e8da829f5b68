//! Integration tests of a fast slice of the generated corpus planned end to end: one module per file beside this one,
//! one test binary, sharing `../support`.

#[path = "../support/mod.rs"]
mod support;

mod open_top;
mod slice;
