//! Shared helpers of the panel tests: the test meshes and the design invariants.
#![allow(dead_code)]

use formwork::mesh::intake::{self, LoadOptions, Units};
use formwork::mesh::TriMesh;
use formwork::model::Design;
use formwork::panels::disk::panel_topology;
use formwork::panels::PanelReport;
use std::collections::BTreeMap;

pub use super::meshes::meshes;

/// A shared mesh scaled so its longest bounding-box side is 0.5 m.
pub fn load_scaled(name: &str) -> Option<TriMesh> {
    let dir = meshes()?;
    let opts = LoadOptions {
        units: Units::M,
        size: Some(0.5),
        open_top: false,
    };
    Some(intake::load(&dir.join(name), &opts).unwrap().mesh)
}

/// Checks the invariants every design must hold: it validates (so its panels partition
/// the sewn faces), every panel is a disk (χ = 1, one boundary loop) without flips or
/// overlap, and every seam edge is a boundary edge of exactly its two panels.
pub fn check_invariants(design: &Design, report: &PanelReport) {
    design.validate().unwrap();
    assert!(report.seams.all_paired, "seams not paired");
    for (p, info) in design.panels.iter().zip(&report.panels) {
        assert!(info.is_disk, "panel {} not a disk", p.id);
        assert_eq!(info.flipped_triangles, 0, "panel {}", p.id);
        assert!(!info.boundary_overlap, "panel {}", p.id);
        let topo = panel_topology(p).unwrap();
        assert_eq!(topo.euler_characteristic(), 1, "panel {}", p.id);
        assert_eq!(topo.boundary_loops().len(), 1, "panel {}", p.id);
    }
    let mut users: BTreeMap<(usize, usize), Vec<usize>> = BTreeMap::new();
    for p in &design.panels {
        for t in &p.triangles {
            for i in 0..3 {
                let (a, b) = (p.sewn_vertices[t[i]], p.sewn_vertices[t[(i + 1) % 3]]);
                users.entry((a.min(b), a.max(b))).or_default().push(p.id);
            }
        }
    }
    for s in &design.seams {
        let v = &s.sewn_vertices;
        let n = if s.closed { v.len() } else { v.len() - 1 };
        for i in 0..n {
            let (a, b) = (v[i], v[(i + 1) % v.len()]);
            let mut u = users[&(a.min(b), a.max(b))].clone();
            u.sort_unstable();
            assert_eq!(u, s.panels.to_vec(), "seam {} edge {a}-{b}", s.id);
        }
    }
}
