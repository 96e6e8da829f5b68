//! A fast slice of the generated corpus (formwork-corpus, seed 1, coarse meshes):
//! one or two shapes of every family planned through `formwork::plan` as
//! `formwork plan` plans them, on a small budget (4 panels, 3 iterations, about
//! 300 working vertices, no supports). Each must plan without falling short
//! (exit 0) and write consistent files: every listed file present and no
//! temporary left, design.json with the reported panels, predicted.obj with the
//! design's vertices and the reported final deviation measured from it against
//! design.json's target, plan.json reading back (checksum) with the hang's
//! direction, and an open-top shape hung with its whole opening within the
//! suspension band of the top. The full corpus at the defaults is `formwork-corpus run`
//! (docs/benchmarks.md).

use formwork::design::opening::Opening;
use formwork::design::optimize::figures::Deviation;
use formwork::mesh::Bvh;
use formwork::model::Design;
use formwork::rig::plan::RigPlan;
use formwork_corpus::{shape, write, Quality};
use nalgebra::Vector3;
use std::path::Path;

use crate::support::export::obj_vertices;
use crate::support::plan::{plan, planned, small};

/// Corpus indices of the slice: blob, torus, bone, sharp T, rounded U, chair,
/// open frame, horns, pocketed ellipsoid, pot.
const SLICE: [usize; 10] = [0, 8, 12, 18, 27, 33, 38, 43, 50, 56];

/// Plans one corpus file and checks what it wrote.
fn plan_and_check(file: &Path, open_top: bool, out: &Path) -> Result<(), String> {
    let name = file.file_name().unwrap().to_string_lossy().into_owned();
    let planned = plan(file, open_top, &small(), out).map_err(|e| format!("{name}: {e}"))?;
    if let Some(s) = planned.shortfall {
        return Err(format!("{name}: falls short: {s:?}"));
    }
    let v = planned.json;
    for f in v["files"]
        .as_array()
        .ok_or(format!("{name}: no files listed"))?
    {
        let f = Path::new(f.as_str().unwrap());
        let written = out.join(f.file_name().unwrap());
        if !written.is_file() {
            return Err(format!("{name}: listed {} not written", f.display()));
        }
    }
    for n in [
        "design.json",
        "predicted.obj",
        "predicted.ply",
        "plan.json",
        "report.html",
    ] {
        if !out.join(n).is_file() {
            return Err(format!("{name}: {n} not written"));
        }
    }
    let leftovers = std::fs::read_dir(out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.') || n.ends_with(".tmp"))
        .count();
    if leftovers > 0 {
        return Err(format!("{name}: {leftovers} temporary files left"));
    }
    let design =
        Design::load(&out.join("design.json")).map_err(|e| format!("{name}: design.json: {e}"))?;
    if Some(design.panels.len() as u64) != v["panels"].as_u64() {
        return Err(format!(
            "{name}: design.json has {} panels, --json says {}",
            design.panels.len(),
            v["panels"]
        ));
    }
    let target = design.mesh.to_trimesh();
    let predicted = obj_vertices(&out.join("predicted.obj"));
    if predicted.len() != design.mesh.positions.len() {
        return Err(format!(
            "{name}: predicted.obj has {} vertices, the design {}",
            predicted.len(),
            design.mesh.positions.len()
        ));
    }
    let measured = Deviation::measure(&target, &Bvh::new(&target), &predicted);
    let reported = v["deviation"]["final"]["max_m"]
        .as_f64()
        .unwrap_or(f64::NAN);
    if (reported - measured.max_m).abs() > 1e-9 * measured.max_m.max(1e-9) {
        return Err(format!(
            "{name}: final max deviation {reported} m, predicted.obj's {} m",
            measured.max_m
        ));
    }
    let plan =
        RigPlan::load(&out.join("plan.json")).map_err(|e| format!("{name}: plan.json: {e}"))?;
    let up: Vec<f64> = v["orientation"]["up"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    if plan
        .frame
        .d
        .iter()
        .zip(&up)
        .any(|(d, u)| (d - u).abs() > 1e-9)
    {
        return Err(format!("{name}: plan.json's frame is not the hang {up:?}"));
    }
    if open_top {
        let opening = Opening::of(&target)
            .map_err(|e| format!("{name}: target: {e}"))?
            .ok_or(format!("{name}: an open-top target without an opening"))?;
        let up = Vector3::new(up[0], up[1], up[2]);
        let band = 0.02 * target.diag();
        let drop = opening.drop(&target.positions, &up);
        if drop > band {
            return Err(format!(
                "{name}: hung along {up:?}, its opening drops {drop} m below the top, more than the band {band} m"
            ));
        }
    }
    eprintln!(
        "{name}: {} panels, deviation max {:.2} % of the diagonal, mean {:.2} %",
        design.panels.len(),
        100.0 * v["deviation"]["final"]["max_rel_diag"].as_f64().unwrap(),
        100.0 * v["deviation"]["final"]["mean_rel_diag"].as_f64().unwrap()
    );
    Ok(())
}

#[test]
fn a_slice_of_the_corpus_plans_and_writes_consistent_files() {
    let dir = tempfile::tempdir().unwrap();
    let shapes: Vec<_> = SLICE
        .iter()
        .map(|&i| shape(1, i, Quality::coarse()).unwrap())
        .collect();
    let entries = write(&shapes, dir.path()).unwrap();
    // Two plans at a time: each is mostly sequential at this size.
    let failures: Vec<String> = std::thread::scope(|s| {
        let handles: Vec<_> = entries
            .chunks(entries.len().div_ceil(2))
            .map(|chunk| {
                let dir = dir.path();
                s.spawn(move || {
                    chunk
                        .iter()
                        .filter_map(|e| {
                            plan_and_check(&dir.join(&e.file), e.open_top, &dir.join(&e.name)).err()
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect()
    });
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The coarse tray (corpus 41: a box with a pocket from the top) has a panel whose
/// boundary runs into a concave corner and back, so its flattened outline touches
/// itself from the start; the outline check must not hold that panel, or every
/// optimizer step and compensation pass is refused and the naive panels are written.
#[test]
fn a_panel_whose_outline_starts_touching_itself_does_not_stop_the_optimizer() {
    let dir = tempfile::tempdir().unwrap();
    let tray = shape(1, 41, Quality::coarse()).unwrap();
    let entries = write(&[tray], dir.path()).unwrap();
    let v = planned(
        &dir.path().join(&entries[0].file),
        &small(),
        &dir.path().join("out"),
    );
    let (naive, optimized) = (
        v["deviation"]["naive"]["max_rel_diag"].as_f64().unwrap(),
        v["deviation"]["optimized"]["max_rel_diag"]
            .as_f64()
            .unwrap(),
    );
    eprintln!(
        "tray: {} iterations ({}), {} compensation passes kept, max deviation {:.2} % → {:.2} %",
        v["iterations"],
        v["stop"],
        v["compensation"]["accepted"],
        100.0 * naive,
        100.0 * optimized
    );
    assert!(
        v["iterations"].as_u64().unwrap() > 0,
        "stopped with {}",
        v["stop"]
    );
    assert!(optimized < naive, "{optimized} not below the naive {naive}");
}

/// Flat-faced shapes whose panels wrapped a concave corner flattened with their
/// outline running into the corner and back along itself (the sharp letter T at
/// 600 working vertices, the box with crossing openings at 1000, 8 panels each:
/// outline vertices 1e-14 m from the other side); the panel stage opens such slits,
/// so no outline vertex of the design is within `MIN_CLEARANCE` of its edge length
/// of another part of its outline.
#[test]
fn flat_faced_panels_have_no_slits() {
    use formwork::mesh::intake::{load, LoadOptions};
    use formwork::mesh::remesh::{remesh, RemeshOptions};
    use formwork::panels::remesh::boundary_loop;
    use formwork::panels::slits::slit_vertices;
    use formwork::panels::{make_panels, vsa::Target, PanelParams};
    let dir = tempfile::tempdir().unwrap();
    for (index, resolution) in [(18, 600), (40, 1000)] {
        let entries = write(&[shape(1, index, Quality::coarse()).unwrap()], dir.path()).unwrap();
        let loaded = load(&dir.path().join(&entries[0].file), &LoadOptions::default()).unwrap();
        let opts = RemeshOptions {
            target_vertices: Some(resolution),
            ..RemeshOptions::default()
        };
        let working = remesh(&loaded.mesh, &opts).unwrap().mesh;
        let mut params = PanelParams::default();
        params.vsa.target = Target::Count(8);
        let (design, _) = make_panels(&working, &params).unwrap();
        for panel in &design.panels {
            let outline: Vec<[f64; 2]> = boundary_loop(panel)
                .unwrap()
                .into_iter()
                .map(|k| panel.vertices_2d[k])
                .collect();
            let slits = slit_vertices(&outline).into_iter().filter(|&s| s).count();
            assert_eq!(
                slits, 0,
                "{}: panel {} has {slits} slit vertices",
                entries[0].file, panel.id
            );
        }
    }
}
