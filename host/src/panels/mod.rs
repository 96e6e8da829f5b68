//! Panel initialization (paper §6.4–6.5, design.md §4): segmentation of the working
//! mesh into near-planar disk patches, their flattening, the seams between them, and
//! the remeshing of flat panels.

pub mod disk;
pub mod flatten;
pub mod metrics;
pub mod spd;
pub mod vsa;
