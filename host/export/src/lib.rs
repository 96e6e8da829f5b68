//! What the workshop takes away: cutting patterns, the predicted shape, the
//! report and the rig plan, each written atomically.

#![forbid(unsafe_code)]

pub mod drawing;
pub mod dxf;
pub mod fill;
pub mod frame;
pub mod from_design;
pub mod gltf;
pub mod layout;
pub mod notches;
pub mod pattern;
pub mod plan;
pub mod render;
pub mod report;
pub mod run;
pub mod shape;
pub mod svg;
