//! Integration tests of the command line: `formwork inspect`, `rig` and `statics` as a user runs them: one module per file beside this one,
//! one test binary, sharing `../support`.

#[path = "../support/mod.rs"]
mod support;

mod inspect;
mod rig;
mod statics;
