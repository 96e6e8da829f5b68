//! Support placement with re-optimization (paper §7) on the procedural shapes cut
//! into panels by the panel stage: each support is followed by a bounded local
//! optimization of the panels and the support variables (rest lengths, plane
//! offsets), a support is kept only if it beats re-optimizing without it, and
//! the unsupported design is re-optimized as often as the supported one, so the
//! stated factors credit the supports and not the extra iterations.
//! Deviations are those placement measures (Eq. 4 correspondences on the target).
//!
//! End to end, the plan (`formwork::plan`, as `formwork plan` runs it) on the
//! slab: its report carries the deviation with and without supports and every
//! support's figures, design.json carries the supports, and a plan without
//! supports (on an egg) places none.

use crate::support::design::sheared_egg;
use crate::support::plan::{at_resolution, planned};
use crate::support::shapes::{hourglass, only, post_with_arm, slab_on_legs, summary, PLASTER};
use formwork::design::optimize::{OptimizeOptions, Physical};
use formwork::mesh::write::{encode, Encoding};
use formwork::mesh::{primitives, Bvh, TriMesh};
use formwork::model::Design;
use formwork::panels::{make_panels, vsa::Target, PanelParams};
use formwork::plan::PlanOptions;
use formwork::supports::strings::string_candidates;
use formwork::supports::SupportOptions;
use formwork::supports::{
    place_and_optimize, ChainEnd, DesignReoptimizer, Kind, SupportFigures, Supported,
};
use nalgebra::{Unit, Vector3};

/// `shape` in `panels` panels, hung along +z from its top, supports of `kind`
/// placed with re-optimization.
fn run(name: &str, shape: TriMesh, kind: Kind, panels: usize) -> (Supported, SupportFigures) {
    let mut pp = PanelParams::default();
    pp.vsa.target = Target::Count(panels);
    run_with(name, shape, kind, pp)
}

/// [`run`] on the panel stage's parameters `pp`.
fn run_with(
    name: &str,
    shape: TriMesh,
    kind: Kind,
    pp: PanelParams,
) -> (Supported, SupportFigures) {
    let design = make_panels(&shape, &pp).expect("panels").0;
    let optimize = OptimizeOptions {
        physical: Physical {
            density: PLASTER,
            epsilon_rel: 0.01,
            ..Physical::default()
        },
        target_max_rel: None,
        ..OptimizeOptions::default()
    };
    let up = Unit::new_normalize(Vector3::z());
    let s = place_and_optimize(&design, up, None, &optimize, &only(kind)).expect("placement");
    let f = s.placement.figures(&s.cast);
    eprintln!(
        "{name}: {} panels; {}; {:?}",
        design.panels.len(),
        summary(&f),
        s.stats,
    );
    assert!(s.placement.unsupported.equilibrium.converged, "{name}");
    assert!(s.placement.supported.equilibrium.converged, "{name}");
    assert!(
        s.stats.iterations > 0,
        "{name}: the optimizer must have moved"
    );
    assert_eq!(s.design.supports.strings.len(), f.strings.len());
    assert_eq!(s.design.supports.cables.len(), f.cables.len());
    assert_eq!(s.design.supports.planes.len(), f.planes.len());
    (s, f)
}

#[test]
fn slab_on_legs_gets_a_plate_under_the_slab_and_deviates_1_5x_less() {
    // The slab in 34 panels, fragments kept: in 8 the plate is placed as
    // well but the re-optimization lowers it below the slab, past the bound
    // below (docs/benchmarks.md, panel economy).
    let mut unmerged = PanelParams {
        min_panel_area_rel: 0.0,
        ..PanelParams::default()
    };
    unmerged.vsa.target = Target::Count(34);
    let (s, f) = run_with("slab on legs", slab_on_legs(), Kind::Plane, unmerged);
    let bottom = 3.0 * 0.5 / 6.0;
    let under = f
        .planes
        .iter()
        .find(|p| (p.normal[2] - 1.0).abs() < 1e-9)
        .expect("a plate holding the slab from below");
    assert!(under.load_full_n > 0.0);
    assert!(under
        .contact
        .iter()
        .all(|&v| (s.cast.target.positions[v].z - bottom).abs() < 1e-9));
    let offset = under.origin_m[2] - bottom;
    eprintln!(
        "  plate under the slab: offset {:.3} mm, load {:.1} N",
        offset * 1e3,
        under.load_full_n
    );
    assert!(
        offset.abs() < 2e-3,
        "the plate stays at the slab's underside"
    );
    assert!(offset != 0.0, "its offset is a variable");
    assert!(f.rms_supported_m < f.rms_unsupported_m / 1.5);
    assert!(f.max_supported_m < f.max_unsupported_m / 1.5);
}

#[test]
fn overhanging_arm_tries_strings_on_its_top_and_keeps_one_only_if_it_beats_the_panels_alone() {
    let (s, f) = run("post with arm", post_with_arm(), Kind::String, 8);
    let cast = &s.cast;
    let cell = 0.5 / 6.0;
    let candidates = string_candidates(cast, &Bvh::new(&cast.target), &[], &only(Kind::String));
    let first = s.placement.attempts.first().expect("a string is tried");
    assert!(candidates.contains(&first.at_vertex));
    let at = cast.target.positions[first.at_vertex];
    assert!(
        at.x > cell && (at.z - 4.0 * cell).abs() < 1e-9,
        "first string on the arm's top, where it sags: {at}"
    );
    let keep = (1.0f64 - only(Kind::String).string_min_improvement).sqrt();
    for a in &s.placement.attempts {
        eprintln!("  {a:?}");
        assert_eq!(a.kept, a.rms_after_m <= keep * a.rms_before_m, "{a:?}");
    }
    for q in &f.strings {
        assert!(q.tension_full_n > 0.0, "slack strings are dropped");
        assert!((q.anchor_m[2] - 0.5).abs() < 1e-9, "anchored on the frame");
    }
    // With the panels re-optimized as often without strings, the arm's sag is
    // compensated by the cut as well as by strings (measured: 6.40 mm RMS both).
    assert!(f.rms_supported_m <= f.rms_unsupported_m * (1.0 + 1e-9));
}

#[test]
fn hourglass_gets_a_taut_cable_around_its_neck_and_deviates_1_005x_less() {
    // In 8 or 10 panels the cable tried does not lower the RMS enough to stay.
    let (s, f) = run("hourglass", hourglass(0.55), Kind::Cable, 9);
    assert_eq!(f.cables.len(), 1, "{:?}", s.placement.attempts);
    let c = &f.cables[0];
    for &v in &c.vertices {
        let q = s.cast.target.positions[v];
        assert!((q.z + 0.08).abs() < 0.02, "on the neck (z = -0.08 m): {q}");
    }
    assert!(c.vertices.len() >= 16, "a ring around the neck");
    let target_length =
        formwork::supports::cables::loop_length(&c.vertices, &s.cast.target.positions);
    eprintln!(
        "  cable: rest {:.2} mm (target loop {:.2} mm), loaded {:.2} mm, tension {:.1} N",
        c.rest_length_m * 1e3,
        target_length * 1e3,
        c.loaded_length_m * 1e3,
        c.tension_full_n
    );
    assert!(c.tension_full_n > 0.0 && c.loaded_length_m > c.rest_length_m);
    assert!(c.rest_length_m != target_length, "its length is a variable");
    assert!(f.rms_supported_m < f.rms_unsupported_m / 1.005);
}

/// A plan of `model` in `panels` panels on a small budget (one start, 4
/// iterations), with `supports` (None: none placed). Plan remeshes to a
/// working resolution (default about 3000 vertices); a small one keeps the
/// test in seconds.
fn plan(
    model: &std::path::Path,
    out: &std::path::Path,
    panels: usize,
    supports: Option<SupportOptions>,
) -> serde_json::Value {
    let options = PlanOptions {
        starts: 1,
        iterations: 4,
        panels,
        supports,
        ..PlanOptions::default()
    };
    planned(model, &at_resolution(600, options), out)
}

#[test]
fn plan_places_supports_reports_them_and_writes_them_into_the_design() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("slab.obj");
    std::fs::write(&model, encode(&slab_on_legs(), Encoding::Obj)).unwrap();
    // In 8 panels at this resolution the optimizer leaves the outline of a
    // panel wrapped around a leg touching itself, which the pattern refuses.
    let v = plan(
        &model,
        &dir.path().join("out"),
        32,
        Some(SupportOptions::default()),
    );
    let s = &v["supports"];
    let rms = |w: &str| s[w]["rms_m"].as_f64().unwrap();
    eprintln!(
        "slab on legs: RMS {:.2} → {:.2} mm",
        rms("without") * 1e3,
        rms("with") * 1e3
    );
    let design = Design::load(&dir.path().join("out/design.json")).unwrap();
    let f = &s["figures"];
    let count = |k: &str| f[k].as_array().unwrap().len();
    assert_eq!(design.supports.strings.len(), count("strings"));
    assert_eq!(design.supports.planes.len(), count("planes"));
    assert_eq!(design.supports.cables.len(), count("cables"));
    assert!(count("strings") + count("planes") + count("cables") > 0);
    assert!(rms("with") < rms("without"));
    assert_eq!(v["deviation"]["final"], s["with"]);
    for q in f["strings"].as_array().unwrap() {
        assert!(q["unloaded_length_m"].as_f64().unwrap() > 0.0);
        assert!(q["tension_full_n"].as_f64().unwrap() > 0.0);
    }
    for q in f["planes"].as_array().unwrap() {
        assert!(q["load_full_n"].as_f64().unwrap() > 0.0);
        assert_eq!(q["origin_m"].as_array().unwrap().len(), 3);
    }
}

#[test]
fn no_supports_places_none() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("egg.obj");
    let mut egg = primitives::icosphere(0.1, 2);
    for p in &mut egg.positions {
        p.z *= 1.3;
    }
    std::fs::write(&model, encode(&egg, Encoding::Obj)).unwrap();
    let v = plan(&model, &dir.path().join("out"), 8, None);
    assert!(v["supports"].is_null());
    let design = Design::load(&dir.path().join("out/design.json")).unwrap();
    assert_eq!(design.supports, Default::default());
    assert_eq!(
        v["deviation"]["before_equalization"],
        v["deviation"]["optimized"]
    );
}

/// The slab on legs (a flat top, thin legs, sharp creases) in plan's default
/// 8 panels: every panel a disk without flips, and 8 of them.
#[test]
fn the_slab_s_default_panels_are_the_count_asked_for() {
    let mut pp = PanelParams::default();
    pp.vsa.target = Target::Count(8);
    let (design, report) = make_panels(&slab_on_legs(), &pp).expect("panels");
    design.validate().unwrap();
    assert_eq!(design.panels.len(), 8, "{:?}", report.notes);
    assert!(report
        .panels
        .iter()
        .all(|p| p.is_disk && p.flipped_triangles == 0 && !p.boundary_overlap));
}

/// The sheared egg hung off vertical, strings placed with `iterations`
/// optimizer iterations per re-optimization: the design, d, the options and
/// the result.
fn egg_with_strings(
    iterations: usize,
) -> (
    Design,
    Unit<Vector3<f64>>,
    OptimizeOptions,
    SupportOptions,
    Supported,
) {
    let design = sheared_egg(4.0);
    let mut optimize = OptimizeOptions {
        target_max_rel: None,
        ..OptimizeOptions::default()
    };
    optimize.physical.epsilon_rel = 0.06;
    let opts = SupportOptions {
        reoptimize_iterations: iterations,
        ..only(Kind::String)
    };
    let up = Unit::new_normalize(Vector3::new(0.1, -0.05, 1.0));
    let s = place_and_optimize(&design, up, None, &optimize, &opts).expect("placement");
    (design, up, optimize, opts, s)
}

/// Placement measures every configuration vertex by vertex against one target,
/// so its re-optimizations keep the design's mesh: the sheared egg, which the
/// optimizer alone remeshes (design_opt_remesh), keeps its vertices through
/// placement and through the unsupported design's extra runs. (A remesh there
/// renumbered the bunny's vertices at 0.5 m, and `plan` panicked.)
#[test]
fn support_reoptimization_keeps_the_mesh_a_remesh_would_renumber() {
    let (design, _, _, _, s) = egg_with_strings(12);
    let n = design.mesh.positions.len();
    for (what, d) in [
        ("supported", &s.design),
        ("unsupported", &s.unsupported_design),
    ] {
        d.validate().unwrap_or_else(|e| panic!("{what}: {e}"));
        assert_eq!(d.mesh.positions.len(), n, "{what}");
    }
    assert_eq!(s.placement.supported.equilibrium.positions.len(), n);
    assert!(s.stats.iterations > 0, "the optimizer must have moved");
}

/// The unsupported design is re-optimized as often as the supported one was
/// on its way; the runs placement already made of it (the references of its
/// attempts before a support was kept) are taken over, not run again: the
/// result is the chain run from scratch, bit for bit, in fewer runs.
#[test]
fn the_unsupported_chain_reuses_placement_s_references_and_matches_a_fresh_chain() {
    let (design, up, optimize, opts, s) = egg_with_strings(3);
    let p = &s.placement;
    eprintln!(
        "chain runs {}, placement's unsupported runs {}, attempts {}, {:?}",
        p.chain_runs,
        p.unsupported_chain.len(),
        p.attempts.len(),
        s.stats
    );
    assert!(p.chain_runs > 0 && !p.unsupported_chain.is_empty());

    let mut fresh = DesignReoptimizer::new(&design, up, &optimize, &opts).expect("reoptimizer");
    let cast = fresh.cast().expect("cast");
    let mut u = cast
        .run(cast.model.clone(), &cast.start, &mut fresh)
        .expect("first run");
    for _ in 0..p.chain_runs {
        let next = cast
            .run(u.model.clone(), &u.equilibrium.positions, &mut fresh)
            .expect("run");
        if !next.equilibrium.converged {
            break;
        }
        u = next;
    }
    assert_eq!(u.equilibrium.positions, p.unsupported.equilibrium.positions);
    assert_eq!(u.model.rest, p.unsupported.model.rest);
    // Placement's own runs: the first, one per attempt, one per reference;
    // the chain's then adds only the runs it did not take over.
    let references = p.attempts.len();
    let reused = p.chain_runs.min(p.unsupported_chain.len());
    assert!(s.stats.runs <= 1 + p.attempts.len() + references + p.chain_runs - reused);
}

/// A re-optimization that cannot move the design (no iterations) gives the
/// configuration back unchanged: placement then runs each configuration's
/// reference once, knows the unsupported chain ends there ([`ChainEnd::Fixed`]),
/// and makes no further run of it — one run more of the result still gives it
/// back bit for bit.
#[test]
fn a_configuration_its_run_gives_back_is_not_run_again() {
    let (design, up, optimize, opts, s) = egg_with_strings(0);
    let p = &s.placement;
    eprintln!(
        "chain runs {}, attempts {}, end {:?}, {:?}",
        p.chain_runs,
        p.attempts.len(),
        p.unsupported_chain_end,
        s.stats
    );
    assert!(!p.attempts.is_empty());
    assert_eq!(p.unsupported_chain_end, ChainEnd::Fixed);
    // The first run, one per attempt, and one reference per configuration
    // placement stood on (the unsupported one and one per kept support): none
    // for the later attempts from the same configuration, none for the chain.
    let kept = p.attempts.iter().filter(|a| a.kept).count();
    assert_eq!(s.stats.runs, 1 + p.attempts.len() + 1 + kept);

    let mut fresh = DesignReoptimizer::new(&design, up, &optimize, &opts).expect("reoptimizer");
    let cast = fresh.cast().expect("cast");
    let again = cast
        .run(
            p.unsupported.model.clone(),
            &p.unsupported.equilibrium.positions,
            &mut fresh,
        )
        .expect("run");
    assert!(again.same_as(&p.unsupported));
}
