//! Design: the panels a cast is sewn from, the inverse design that shapes them
//! (the objective of paper §5, the search over hanging orientations of §6.2–6.3)
//! and the external supports.
//!
//! - [`model`]: the design as the later stages read it (panels, seams, suspension).
//! - [`panels`]: segmentation, flattening, remeshing and seam equalization.
//! - [`supports`]: strings, planes and cables placed and kept by a fair comparison.
//! - [`sphere`]: Fibonacci sampling of directions, spherical angles, tangent frames.
//! - [`hull2d`]: planar convex hulls and support functions.
//! - [`centroid`]: volume and centre of mass of the filled solid, with derivatives.
//! - [`opening`]: an open-top target's pour opening, kept on top.
//! - [`stability`]: suspension set, suspension polygon and Φ(d) of Eq. 10.
//! - [`stability_map`]: Φ and Φ̂ on the sphere, the compactness filter, the peaks.
//! - [`sampling`]: the sampling loop that turns the map into ranked orientations.
//! - [`race`]: starts of one batch compared at a checkpoint; one far behind stops.
//! - [`render`]: the map as an equirectangular PNG.
//! - [`objective`]: the terms of Eq. 9 with their gradients, scale-free weights.
//! - [`adjoint`]: the total derivative of solve-then-evaluate (adjoint method).
//! - [`mod@optimize`]: L-BFGS on panels, orientation and string lengths; the orientation search.
//! - [`robustness`]: its response to a slightly different plaster density or fill level.
//! - [`pour`]: the equilibrium it reaches when filled level by level, as a cast is.

#![forbid(unsafe_code)]

pub mod adjoint;
pub mod centroid;
pub mod hull2d;
pub mod model;
pub mod objective;
pub mod opening;
pub mod optimize;
pub mod panels;
pub mod pour;
pub mod race;
pub mod render;
pub mod robustness;
pub mod sampling;
pub mod sphere;
pub mod stability;
pub mod stability_map;
pub mod statics;
pub mod supports;

pub use optimize::{optimize, OptimizeOptions, Optimized};
