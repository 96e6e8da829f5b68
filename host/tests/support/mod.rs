//! The support every integration-test binary of this crate shares: the test
//! meshes' folder, the peers (Python, Chromium, CalculiX), small models and the
//! set-ups of each topic, and the one [`plan`](plan::plan) helper that runs
//! `formwork::plan` the way `formwork plan` does. A binary uses what it needs.
#![allow(dead_code, unused_imports)]

pub mod design;
pub mod export;
pub mod meshes;
pub mod panels;
pub mod physics;
pub mod plan;
pub mod shapes;
