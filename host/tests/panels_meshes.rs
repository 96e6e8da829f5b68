//! The panel stage on the shared test meshes, scaled to 0.5 m.

mod panels_support;

use formwork::panels::report::stretch_range;
use formwork::panels::vsa::Target;
use formwork::panels::{make_panels, PanelParams};
use panels_support::{check_invariants, load_scaled};

/// Stretch bound the default parameters guarantee (panels outside it are split).
const STRETCH_BOUND: f64 = 1.2;

fn run(
    name: &str,
    target: Option<Target>,
) -> Option<(formwork::model::Design, formwork::panels::PanelReport)> {
    let mesh = load_scaled(name)?;
    let mut params = PanelParams::default();
    if let Some(t) = target {
        params.vsa.target = t;
    }
    let (design, report) = make_panels(&mesh, &params).unwrap();
    check_invariants(&design, &report);
    let (least, worst) = stretch_range(&report.panels);
    eprintln!(
        "{name}: {} panels, {} seams, stretch [{least:.4}, {worst:.4}], seam mismatch {:.2e} m",
        design.panels.len(),
        design.seams.len(),
        report.seams.max_length_mismatch_m
    );
    for p in &report.panels {
        assert!(
            p.max_stretch <= STRETCH_BOUND && p.min_stretch >= 1.0 / STRETCH_BOUND,
            "{name}: {p:?}"
        );
    }
    Some((design, report))
}

#[test]
fn knot1_genus_one_gives_only_disk_panels() {
    run("knot1.off", None);
}

#[test]
fn eight_genus_two_gives_only_disk_panels() {
    run("eight.off", None);
}

#[test]
fn sphere_in_eight_panels_is_injective_with_bounded_stretch() {
    if let Some((design, _)) = run("sphere.off", Some(Target::Count(8))) {
        assert_eq!(design.panels.len(), 8);
    }
}

#[test]
fn letters_with_the_default_count_are_injective_with_bounded_stretch() {
    for name in [
        "S_round.stl",
        "G_round.stl",
        "H_round.stl",
        "S.stl",
        "G.stl",
        "H.stl",
    ] {
        run(name, None);
    }
}

/// The hand and the bunny at plan's working resolution (about 3000 vertices) and
/// plan's 8 panels: their fingers and ears split the panels many times, and
/// without the merge of fragments 15 of the hand's 51 panels had under 20
/// triangles and two of the bunny's 33 one triangle. Every panel now holds at
/// least the merge's share of the surface.
#[test]
fn curved_models_leave_no_fragment_panels() {
    use formwork::mesh::{remesh, RemeshOptions};
    for name in ["hand.off", "bunny.off"] {
        let Some(mesh) = load_scaled(name) else {
            return;
        };
        let working = remesh(&mesh, &RemeshOptions::default()).unwrap().mesh;
        let mut params = PanelParams::default();
        params.vsa.target = Target::Count(8);
        let (design, report) = make_panels(&working, &params).unwrap();
        check_invariants(&design, &report);
        let total: f64 = report.panels.iter().map(|p| p.area_3d_m2).sum();
        let least = report
            .panels
            .iter()
            .map(|p| p.area_3d_m2 / total)
            .fold(f64::INFINITY, f64::min);
        eprintln!(
            "{name}: {} panels, the smallest {:.2} % of the surface",
            design.panels.len(),
            100.0 * least
        );
        assert!(least >= params.min_panel_area_rel, "{name}: {least}");
        for p in &report.panels {
            assert!(p.max_stretch <= STRETCH_BOUND && p.min_stretch >= 1.0 / STRETCH_BOUND);
        }
    }
}
