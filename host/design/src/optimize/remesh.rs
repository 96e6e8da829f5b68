//! The remesh of a leg's end (paper §6.5; when and why: [`super::driver`]):
//! the worn panels of the current design re-triangulated, the supports
//! renumbered to the new sewn vertices (or the remesh refused), and positions
//! carried from the old sewn vertices to the new ones.
//!
//! The current variables are stored into the design; every panel with a
//! triangle above the worn threshold (none above it: the single worst panel) is
//! remeshed by [`remesh_panels`] (spade's refined constrained Delaunay
//! triangulation; partner panels of split seam edges follow). New sewn vertices
//! take their 3-D target position and their warm start by the [`Transfer`]'s
//! barycentric weights in the old panel triangles, so the new target lies on
//! the old one and the warm start on the old equilibrium. Supports
//! are renumbered: strings and cables must sit on kept vertices (a remesh that
//! would drop one is refused); a plane's contact region keeps the new vertices
//! whose heaviest source was in it. A remesh that leaves a triangle at least as
//! thin as before is refused too.

use nalgebra::Point3;
use serde::Serialize;

use super::figures::Deviation;
use super::problem::{Params, Problem};
use crate::model::{Design, ModelError};
use crate::panels::remesh::{max_aspect, remesh_panels, RemeshError, RemeshParams, Transfer};

/// Why a remesh was refused.
#[derive(Debug, thiserror::Error)]
pub enum RestartError {
    /// The panel remesher failed.
    #[error("remesh: {0}")]
    Remesh(#[from] RemeshError),
    /// A string or cable sits on a vertex the remesh drops.
    #[error("{support} {index} is attached to sewn vertex {vertex}, which the remesh drops")]
    SupportDropped {
        /// "string" or "cable".
        support: &'static str,
        /// Its index in the design.
        index: usize,
        /// The old sewn vertex.
        vertex: usize,
    },
    /// The remeshed design is invalid.
    #[error("remeshed design: {0}")]
    Invalid(#[from] ModelError),
    /// The remesh left a triangle at least as thin as before.
    #[error("remeshing left aspect ratio {after:.1} (was {before:.1})")]
    NoImprovement {
        /// Worst aspect ratio over the remeshed panels before.
        before: f64,
        /// ... and after.
        after: f64,
    },
}

/// One remesh during an optimization.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Remeshing {
    /// Index in [`super::Optimized::history`] of the remeshed design's objective
    /// (the new baseline).
    pub history_index: usize,
    /// Panels re-triangulated (the worn ones and their seam partners).
    pub panels: Vec<usize>,
    /// Largest triangle aspect ratio over those panels before (1: equilateral).
    pub aspect_before: f64,
    /// ... and after.
    pub aspect_after: f64,
    /// Sewn vertices before.
    pub vertices_before: usize,
    /// Sewn vertices after.
    pub vertices_after: usize,
    /// Deviation from the starting design's target of the design handed over
    /// to this remesh (the end of the leg before it).
    pub deviation_before: Deviation,
    /// ... and of the end of the leg on the remeshed design.
    pub deviation_after: Deviation,
    /// Whether the returned design carries this remesh (false: an earlier
    /// design deviated less and was returned instead).
    pub kept: bool,
}

/// A remeshed design, the transfer from the old sewn vertices and the
/// record (its history index and deviations for the driver to fill in).
pub(super) struct Remeshed {
    pub design: Design,
    pub transfer: Transfer,
    pub record: Remeshing,
}

/// The remesh of `design` (its problem `problem`) at the variables `params`:
/// the panels with a triangle whose aspect ratio is above `worn_above`, or
/// the worst panel when none is (module doc).
pub(super) fn remesh(
    design: &Design,
    problem: &Problem,
    params: &Params,
    worn_above: f64,
) -> Result<Remeshed, RestartError> {
    let mut stored = design.clone();
    let stability = design.orientation.as_ref().and_then(|o| o.stability);
    problem.store(params, &mut stored, stability);
    let aspects: Vec<f64> = stored.panels.iter().map(max_aspect).collect();
    let mut chosen: Vec<usize> = (0..aspects.len())
        .filter(|&p| aspects[p] > worn_above)
        .collect();
    if chosen.is_empty() {
        let worst = (0..aspects.len()).fold(0, |w, p| if aspects[p] > aspects[w] { p } else { w });
        chosen.push(worst);
    }
    let (mut new, transfer, panels) = remesh_panels(&stored, &chosen, &RemeshParams::default())?;
    carry_supports(&stored, &mut new, &transfer)?;
    new.validate()?;
    let worst = |d: &Design| {
        panels
            .iter()
            .map(|&p| max_aspect(&d.panels[p]))
            .fold(1.0, f64::max)
    };
    let (before, after) = (worst(&stored), worst(&new));
    if after >= before {
        return Err(RestartError::NoImprovement { before, after });
    }
    let record = Remeshing {
        history_index: 0,
        vertices_before: stored.mesh.positions.len(),
        vertices_after: new.mesh.positions.len(),
        panels,
        aspect_before: before,
        aspect_after: after,
        deviation_before: Deviation::default(),
        deviation_after: Deviation::default(),
        kept: true,
    };
    Ok(Remeshed {
        design: new,
        transfer,
        record,
    })
}

/// `positions` (m, old sewn vertices) carried to the new ones.
pub(super) fn carry(transfer: &Transfer, positions: &[Point3<f64>]) -> Vec<Point3<f64>> {
    let old: Vec<[f64; 3]> = positions.iter().map(|p| [p.x, p.y, p.z]).collect();
    transfer.apply(&old).into_iter().map(Point3::from).collect()
}

/// Renumbers `new`'s supports (copied from `old`) to the new sewn vertices.
fn carry_supports(old: &Design, new: &mut Design, transfer: &Transfer) -> Result<(), RestartError> {
    let mut kept = vec![None; old.mesh.positions.len()];
    for (v, src) in transfer.sources.iter().enumerate() {
        if let [(o, w)] = src[..] {
            if w == 1.0 {
                kept[o] = Some(v);
            }
        }
    }
    let map = |support, index, vertex: usize| {
        kept[vertex].ok_or(RestartError::SupportDropped {
            support,
            index,
            vertex,
        })
    };
    for (i, s) in new.supports.strings.iter_mut().enumerate() {
        s.vertex = map("string", i, s.vertex)?;
    }
    for (i, c) in new.supports.cables.iter_mut().enumerate() {
        for v in c.vertices.iter_mut() {
            *v = map("cable", i, *v)?;
        }
    }
    for p in new.supports.planes.iter_mut() {
        if p.contact.is_empty() {
            continue;
        }
        let mut region = vec![false; old.mesh.positions.len()];
        for &v in &p.contact {
            region[v] = true;
        }
        p.contact = (0..transfer.sources.len())
            .filter(|&v| {
                let heaviest = transfer.sources[v].iter().fold(
                    (usize::MAX, f64::NEG_INFINITY),
                    |b, &(o, w)| {
                        if w > b.1 {
                            (o, w)
                        } else {
                            b
                        }
                    },
                );
                heaviest.0 != usize::MAX && region[heaviest.0]
            })
            .collect();
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{PlaneSupport, StringSupport};
    use crate::panels::{make_panels, vsa::Target, PanelParams};
    use formwork_mesh::primitives;

    fn string_at(vertex: usize) -> StringSupport {
        StringSupport {
            anchor: [0.0, 0.0, 1.0],
            vertex,
            rest_length: 0.5,
            stiffness: 100.0,
        }
    }

    /// Supports follow the remesh: a string on a seam vertex keeps its point, one
    /// on a dropped interior vertex refuses the remesh, and a plane's contact
    /// region stays on the panel it covered.
    #[test]
    fn supports_are_renumbered_or_the_remesh_is_refused() {
        let mut params = PanelParams::default();
        params.vsa.target = Target::Count(4);
        let (mut design, _) = make_panels(&primitives::icosphere(0.1, 2), &params).unwrap();
        let panel = design.panels[0].clone();
        let on_seam: std::collections::HashSet<usize> = (design.seams.iter())
            .flat_map(|s| s.sewn_vertices.iter().copied())
            .collect();
        let seam_vertex = *(panel.sewn_vertices.iter())
            .find(|v| on_seam.contains(v))
            .expect("panel 0 is on a seam");
        let interior = *(panel.sewn_vertices.iter())
            .find(|v| !on_seam.contains(v))
            .expect("panel 0 has an interior vertex");
        design.supports.strings.push(string_at(seam_vertex));
        design.supports.planes.push(PlaneSupport {
            point: [0.0, 0.0, -0.2],
            normal: [0.0, 0.0, 1.0],
            stiffness: 1e3,
            contact: panel.sewn_vertices.clone(),
        });
        let (mut new, transfer, remeshed) =
            remesh_panels(&design, &[0], &RemeshParams::default()).unwrap();
        assert!(remeshed.contains(&0));
        carry_supports(&design, &mut new, &transfer).unwrap();
        new.validate().unwrap();
        let s = &new.supports.strings[0];
        assert_eq!(
            new.mesh.positions[s.vertex],
            design.mesh.positions[seam_vertex]
        );
        let contact = &new.supports.planes[0].contact;
        let panel0: std::collections::HashSet<usize> =
            new.panels[0].sewn_vertices.iter().copied().collect();
        assert!(
            contact.len() >= panel0.len() / 2,
            "{} of {}",
            contact.len(),
            panel0.len()
        );
        assert!(contact.iter().all(|v| panel0.contains(v)));

        design.supports.strings.push(string_at(interior));
        let (mut new, transfer, _) =
            remesh_panels(&design, &[0], &RemeshParams::default()).unwrap();
        match carry_supports(&design, &mut new, &transfer) {
            Err(RestartError::SupportDropped {
                index: 1, vertex, ..
            }) => {
                assert_eq!(vertex, interior)
            }
            other => panic!("expected the interior string to refuse: {other:?}"),
        }
    }
}
