//! The supports of a solved design as plain data: what the exporter writes into
//! `plan.json` and the report (design frame, SI), and the design.json slot.

use nalgebra::{Point3, Vector3};
use serde::Serialize;

use super::cast::Deviation;
use super::planes::{extent_polygon, in_plane_axis, plane_load};
use crate::model;
use formwork_physics::Model;

/// A string at full fill.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StringFigure {
    /// Attachment vertex (sewn mesh).
    pub vertex: usize,
    /// Frame anchor, m (design frame).
    pub anchor_m: [f64; 3],
    /// Predicted attachment point at full fill, m (design frame).
    pub attachment_m: [f64; 3],
    /// Unloaded cord length between anchor and attachment (what the winch sets), m.
    pub unloaded_length_m: f64,
    /// Cord tension at full fill, N.
    pub tension_full_n: f64,
}

/// A plate at full fill.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlaneFigure {
    /// A point of the plate, m (design frame).
    pub origin_m: [f64; 3],
    /// Unit normal towards the fabric.
    pub normal: [f64; 3],
    /// Unit in-plane axis u (v = normal × u).
    pub u_axis: [f64; 3],
    /// Outline in (u, v) about `origin_m`, m, counter-clockwise seen from the fabric:
    /// the convex hull of the contact region on the target.
    pub extent_m: Vec<[f64; 2]>,
    /// Sewn vertices the plate touches.
    pub contact: Vec<usize>,
    /// Normal load of the fabric on the plate at full fill, N.
    pub load_full_n: f64,
}

/// A cable at full fill.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CableFigure {
    /// The loop of sewn vertices.
    pub vertices: Vec<usize>,
    /// Rest (cut) length, m.
    pub rest_length_m: f64,
    /// Loop length at full fill, m.
    pub loaded_length_m: f64,
    /// Tension at full fill, N.
    pub tension_full_n: f64,
}

/// Every support of a design with its figures, and the deviations they bought.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SupportFigures {
    /// Strings.
    pub strings: Vec<StringFigure>,
    /// Planes.
    pub planes: Vec<PlaneFigure>,
    /// Cables.
    pub cables: Vec<CableFigure>,
    /// RMS deviation without supports, m.
    pub rms_unsupported_m: f64,
    /// RMS deviation with them, m.
    pub rms_supported_m: f64,
    /// Largest deviation without supports, m.
    pub max_unsupported_m: f64,
    /// Largest deviation with them, m.
    pub max_supported_m: f64,
}

/// The figures of `model`'s supports at full-fill positions `x`; plate outlines
/// are taken on the `target` positions.
pub fn support_figures(
    model: &Model,
    x: &[Point3<f64>],
    target: &[Point3<f64>],
    unsupported: &Deviation,
    supported: &Deviation,
) -> SupportFigures {
    let arr = |v: Vector3<f64>| [v.x, v.y, v.z];
    let strings = model
        .strings
        .iter()
        .map(|s| StringFigure {
            vertex: s.attachment[0].0,
            anchor_m: arr(s.anchor),
            attachment_m: arr(s.point(x)),
            unloaded_length_m: s.rest_length_m,
            tension_full_n: s.tension(x),
        })
        .collect();
    let planes = model
        .planes
        .iter()
        .map(|p| {
            let u = in_plane_axis(&p.normal);
            let contact = p.contact.clone().unwrap_or_else(|| (0..x.len()).collect());
            PlaneFigure {
                origin_m: arr(p.origin),
                normal: arr(p.normal),
                u_axis: arr(u),
                extent_m: extent_polygon(&p.origin, &p.normal, &u, &contact, target),
                contact,
                load_full_n: plane_load(p, x),
            }
        })
        .collect();
    let cables = model
        .cables
        .iter()
        .map(|c| CableFigure {
            vertices: c.vertices.clone(),
            rest_length_m: c.rest_length_m,
            loaded_length_m: c.length(x),
            tension_full_n: c.tension(x),
        })
        .collect();
    SupportFigures {
        strings,
        planes,
        cables,
        rms_unsupported_m: unsupported.rms_m,
        rms_supported_m: supported.rms_m,
        max_unsupported_m: unsupported.max_m,
        max_supported_m: supported.max_m,
    }
}

/// The design.json supports slot for `model`'s supports (strings attached at one
/// vertex each, as placement makes them).
pub fn design_supports(model: &Model) -> model::Supports {
    let arr = |v: Vector3<f64>| [v.x, v.y, v.z];
    model::Supports {
        strings: model
            .strings
            .iter()
            .map(|s| model::StringSupport {
                anchor: arr(s.anchor),
                vertex: s.attachment[0].0,
                rest_length: s.rest_length_m,
                stiffness: s.ea_n / s.rest_length_m,
            })
            .collect(),
        cables: model
            .cables
            .iter()
            .map(|c| model::CableSupport {
                vertices: c.vertices.clone(),
                rest_length: c.rest_length_m,
                stiffness: c.ea_n / c.rest_length_m,
            })
            .collect(),
        planes: model
            .planes
            .iter()
            .map(|p| model::PlaneSupport {
                point: arr(p.origin),
                normal: arr(p.normal),
                stiffness: p.stiffness_n_per_m,
                contact: p.contact.clone().unwrap_or_default(),
            })
            .collect(),
    }
}
