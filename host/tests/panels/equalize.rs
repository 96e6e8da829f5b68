//! Seam-length equalization on real panel sets: the shared meshes (a rounded letter
//! and the bunny, scaled to 0.5 m) segmented and flattened by the panel stage, then
//! equalized; every seam's sides agree and no triangle collapsed.

use crate::support::panels::load_scaled;
use formwork::model::Design;
use formwork::panels::equalize::{equalize_seams, EqualizeParams};
use formwork::panels::seams::max_length_mismatch;
use formwork::panels::{make_panels, PanelParams, SeamSummary};

fn smallest_area_ratio(after: &Design, before: &Design) -> f64 {
    let mut least = f64::INFINITY;
    for (p, q) in after.panels.iter().zip(&before.panels) {
        for t in &p.triangles {
            let area = |v: &[[f64; 2]]| {
                let [a, b, c] = t.map(|k| v[k]);
                (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1])
            };
            least = least.min(area(&p.vertices_2d) / area(&q.vertices_2d));
        }
    }
    least
}

fn equalize(name: &str) {
    let Some(mesh) = load_scaled(name) else {
        return;
    };
    let (mut design, _) = make_panels(&mesh, &PanelParams::default()).unwrap();
    let flat = design.clone();
    let r = equalize_seams(&mut design, &EqualizeParams::default()).unwrap();
    let after = max_length_mismatch(&design);
    let ratio = smallest_area_ratio(&design, &flat);
    eprintln!(
        "{name}: {} seams, mismatch {:.4} mm → {:.2e} mm in {} iterations; move max {:.4} mm, rms {:.4} mm; smallest triangle area ratio {ratio:.4}",
        r.seams,
        r.mismatch_before_m * 1e3,
        after * 1e3,
        r.iterations,
        r.max_move_m * 1e3,
        r.rms_move_m * 1e3
    );
    assert!(after <= 1e-7, "{name}: residual {after:.3e} m");
    assert!(after <= 5e-5, "{name}: the issue's 0.05 mm");
    assert!(ratio >= 0.5, "{name}: a triangle shrank to {ratio}");
    assert!(r.max_move_m < 1e-3, "{name}: moved {} m", r.max_move_m);
    design.validate().unwrap();
    assert!(SeamSummary::of(&design).all_paired);
}

#[test]
fn rounded_s_seams_are_equal_after_equalization() {
    equalize("S_round.stl");
}

#[test]
fn bunny_seams_are_equal_after_equalization() {
    equalize("bunny.off");
}
