//! Integration tests of the exported files: patterns, predicted shape, report, design files and plan.json: one module per file beside this one,
//! one test binary, sharing `../support`.

#[path = "../support/mod.rs"]
mod support;

mod cli;
mod design;
mod outline_grid;
mod plan;
mod plan_cli;
mod report;
