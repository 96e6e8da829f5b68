//! One export run: render every output in memory (so a failure while building
//! leaves nothing on disk), check that every file can be written (so a directory
//! in the way or a read-only directory leaves nothing either), then write each
//! file atomically, recording what was written so a failure part-way says which
//! files are complete.
//!
//! Files, in the output directory: `patterns.svg`, `patterns.dxf`,
//! `report.html`, and with a predicted shape `predicted.ply`,
//! `predicted.obj` and `predicted.glb` (target and predicted shape, y-up: see
//! [`super::gltf`]), and with a plan `plan.json`.

use super::dxf::pattern_dxf;
use super::frame::ShapeFrame;
use super::gltf::{shapes_glb, GltfShape};
use super::pattern::{build_pattern, PatternError, PatternInput, PatternParams};
use super::report::study::StudyRow;
use super::report::viewer::{Field, Per, SeamLine, Which};
use super::report::{report_html, ColouredShape, Metric, ReportInput, StabilitySample};
use super::shape::{shape_obj, shape_ply, surface_deviation, ShapeError};
use super::svg::pattern_svg;
use formwork_atomic::{write_set, WriteError};
use formwork_design::model::Design;
use formwork_mesh::TriMesh;
use formwork_physics::wrinkles::is_wrinkled;
use formwork_rig::plan::{PlanIssue, RigPlan};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// A predicted (equilibrium) shape on the target's topology.
#[derive(Clone, Copy, Debug)]
pub struct Predicted<'a> {
    /// Deformed positions and faces, m.
    pub mesh: &'a TriMesh,
    /// Principal stretches `[λ₁ ≥ λ₂]` per face.
    pub stretches: &'a [[f64; 2]],
    /// The larger principal membrane tension per face, N/m.
    pub tensions: &'a [f64],
}

/// Everything one export run draws from.
#[derive(Clone, Copy, Debug)]
pub struct ExportInput<'a> {
    /// Model name (titles, OBJ object name).
    pub name: &'a str,
    /// Panels, seams and marks.
    pub pattern: &'a PatternInput,
    /// The target (sewn) shape, m.
    pub target: &'a TriMesh,
    /// The predicted shape, when a forward solve was run.
    pub predicted: Option<Predicted<'a>>,
    /// Stability map samples (may be empty).
    pub stability: &'a [StabilitySample],
    /// The hanging direction, if chosen.
    pub up: Option<[f64; 3]>,
    /// Extra metrics rows for the report (objective terms, solver figures …).
    pub metrics: &'a [Metric],
    /// The rig plan to write beside the patterns.
    pub plan: Option<&'a RigPlan>,
    /// The design the pattern was made from: the report's 3-D view colours its
    /// panels and draws its seams on the shape with its topology.
    pub design: Option<&'a Design>,
    /// The panel-count study's rows for the report (empty: none was run).
    pub panel_study: &'a [StudyRow],
    /// The statics map of the target: per target vertex the load no tension-only
    /// membrane on the target can carry, |rᵢ|/aᵢ in Pa
    /// ([`formwork_physics::statics::Statics::unbalanced_pa`]); the report colours
    /// the target with it.
    pub statics: Option<&'a [f64]>,
}

/// Export tunables.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ExportParams {
    /// Pattern geometry and layout.
    pub pattern: PatternParams,
}

/// Why an export failed.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// The pattern could not be built.
    #[error("cutting pattern: {0}")]
    Pattern(#[from] PatternError),
    /// The predicted shape is inconsistent.
    #[error("predicted shape: {0}")]
    Shape(#[from] ShapeError),
    /// The plan failed its own checks.
    #[error("rig plan: {}", .0.iter().map(ToString::to_string).collect::<Vec<_>>().join("; "))]
    Plan(Vec<PlanIssue>),
    /// The output directory could not be created (nothing was written).
    #[error("cannot create {}: {source} (nothing was written)", path.display())]
    CreateDir {
        /// The directory.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// Writing a file failed (the error lists what was written before).
    #[error(transparent)]
    Write(#[from] WriteError),
}

impl ExportError {
    /// Whether the input was at fault (exit code 3) rather than I/O (exit code 1).
    pub fn is_invalid_input(&self) -> bool {
        matches!(self, Self::Pattern(_) | Self::Shape(_) | Self::Plan(_))
    }
}

/// One seam in the summary.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SeamFigures {
    /// Seam letter.
    pub label: String,
    /// Sew-line length of each side, m.
    pub lengths_m: [f64; 2],
    /// Notches per side.
    pub notches: usize,
}

/// What an export run produced.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ExportSummary {
    /// Panel count.
    pub panels: usize,
    /// Per seam.
    pub seams: Vec<SeamFigures>,
    /// Largest difference between the two sides of a seam, m.
    pub max_seam_mismatch_m: f64,
    /// Area inside all cut lines, m².
    pub fabric_area_m2: f64,
    /// Length of fabric used along the roll, m.
    pub fabric_length_m: f64,
    /// Fabric width, m.
    pub fabric_width_m: f64,
    /// Fraction of the used fabric inside cut lines.
    pub utilisation: f64,
    /// Mean and largest deviation of the predicted shape from the target, m.
    pub deviation_m: Option<[f64; 2]>,
    /// Faces flagged as wrinkled ([`is_wrinkled`], the paper's §8.6 rule).
    pub wrinkled_faces: Option<usize>,
    /// The files written, in order.
    pub files: Vec<PathBuf>,
}

/// The outputs rendered in memory: (file name, content) in writing order.
pub struct Rendered {
    /// Files to write; a caller may add its own (e.g. `design.json`) so that all
    /// of a run's outputs are checked and written together.
    pub files: Vec<(&'static str, Vec<u8>)>,
    /// The summary (without `files`).
    pub summary: ExportSummary,
}

/// Builds every output in memory.
pub fn render(input: &ExportInput, params: &ExportParams) -> Result<Rendered, ExportError> {
    let pattern = build_pattern(input.pattern, &params.pattern)?;
    let frame = ShapeFrame::of(input.plan, input.up);
    let mut fields = Vec::new();
    let mut files: Vec<(&'static str, Vec<u8>)> = vec![
        ("patterns.svg", pattern_svg(&pattern).into_bytes()),
        ("patterns.dxf", pattern_dxf(&pattern).into_bytes()),
    ];
    let mut deviation_m = None;
    let mut wrinkled_faces = None;
    let mut report_pred = None;
    let mut target_dev = None;
    let shape_data;
    if let Some(p) = input.predicted {
        for (what, found) in [
            ("principal stretches", p.stretches.len()),
            ("principal tensions", p.tensions.len()),
        ] {
            if found != p.mesh.faces.len() {
                return Err(ShapeError::Length {
                    what,
                    found,
                    expected: p.mesh.faces.len(),
                    of: "faces",
                }
                .into());
            }
        }
        let dev = surface_deviation(p.mesh, input.target);
        // The paper's §8.6 rule, the one the supports stage places against.
        let wrinkles: Vec<bool> = p.stretches.iter().map(|s| is_wrinkled(*s)).collect();
        files.push((
            "predicted.ply",
            shape_ply(p.mesh, &dev, &wrinkles)?.into_bytes(),
        ));
        files.push(("predicted.obj", shape_obj(p.mesh, input.name)?.into_bytes()));
        let dev_target = surface_deviation(input.target, p.mesh);
        files.push((
            "predicted.glb",
            shapes_glb(
                &[
                    GltfShape {
                        name: "target",
                        mesh: input.target,
                        deviation: &dev_target,
                    },
                    GltfShape {
                        name: "predicted",
                        mesh: p.mesh,
                        deviation: &dev,
                    },
                ],
                &frame,
            )?,
        ));
        let mean = dev.iter().sum::<f64>() / dev.len().max(1) as f64;
        deviation_m = Some([mean, dev.iter().cloned().fold(0.0, f64::max)]);
        wrinkled_faces = Some(wrinkles.iter().filter(|w| **w).count());
        fields.push(Field {
            key: "wrinkle".into(),
            label: "wrinkle-prone faces".into(),
            unit: "(1: wrinkle-prone)".into(),
            scale: 1.0,
            shape: Which::Predicted,
            per: Per::Face,
            categorical: false,
            values: wrinkles.iter().map(|&w| f64::from(u8::from(w))).collect(),
        });
        fields.push(Field {
            key: "tension".into(),
            label: "principal tension".into(),
            unit: "N/m".into(),
            scale: 1.0,
            shape: Which::Predicted,
            per: Per::Face,
            categorical: false,
            values: p.tensions.to_vec(),
        });
        shape_data = (dev, dev_target);
        report_pred = Some(ColouredShape {
            mesh: p.mesh,
            deviation: &shape_data.0,
        });
        target_dev = Some(shape_data.1.as_slice());
    }
    if let Some(unbalanced) = input.statics {
        if unbalanced.len() != input.target.positions.len() {
            return Err(ShapeError::Length {
                what: "statics map",
                found: unbalanced.len(),
                expected: input.target.positions.len(),
                of: "target vertices",
            }
            .into());
        }
        fields.push(Field {
            key: "statics".into(),
            label: "unbalanced load (statics)".into(),
            unit: "Pa".into(),
            scale: 1.0,
            shape: Which::Target,
            per: Per::Vertex,
            categorical: false,
            values: unbalanced.to_vec(),
        });
    }
    let seams = match input.design {
        Some(design) => design_overlay(design, input, &pattern, &mut fields),
        None => Vec::new(),
    };
    let html = report_html(&ReportInput {
        title: input.name,
        metrics: input.metrics,
        pattern: &pattern,
        stability: input.stability,
        up: input.up,
        target: input.target,
        target_deviation: target_dev,
        predicted: report_pred,
        frame,
        fields: &fields,
        seams: &seams,
        plan: input.plan,
        panel_study: input.panel_study,
    });
    files.push(("report.html", html.into_bytes()));
    if let Some(plan) = input.plan {
        let issues = plan.check();
        if !issues.is_empty() {
            return Err(ExportError::Plan(issues));
        }
        files.push(("plan.json", plan.to_json().into_bytes()));
    }
    let lay = &pattern.layout;
    let summary = ExportSummary {
        panels: pattern.pieces.len(),
        seams: pattern
            .seams
            .iter()
            .map(|s| SeamFigures {
                label: s.label.clone(),
                lengths_m: s.lengths,
                notches: s.notches,
            })
            .collect(),
        max_seam_mismatch_m: pattern
            .seams
            .iter()
            .map(|s| (s.lengths[0] - s.lengths[1]).abs())
            .fold(0.0, f64::max),
        fabric_area_m2: lay.fabric_area,
        fabric_length_m: lay.length,
        fabric_width_m: lay.fabric_width,
        utilisation: lay.utilisation(),
        deviation_m,
        wrinkled_faces,
        files: Vec::new(),
    };
    Ok(Rendered { files, summary })
}

/// The design's panels as a 3-D colouring and its seams as lines, on the
/// shape with the design's topology (the predicted one when there is one);
/// none when neither shape has it.
fn design_overlay(
    design: &Design,
    input: &ExportInput,
    pattern: &super::pattern::Pattern,
    fields: &mut Vec<Field>,
) -> Vec<SeamLine> {
    let faces = design.mesh.faces.len();
    let vertices = design.mesh.positions.len();
    let fits = |m: &TriMesh| m.faces.len() == faces && m.positions.len() == vertices;
    let shape = match input.predicted {
        Some(p) if fits(p.mesh) => Which::Predicted,
        _ if fits(input.target) => Which::Target,
        _ => return Vec::new(),
    };
    let mut panel = vec![0.0; faces];
    for p in &design.panels {
        for &f in &p.sewn_faces {
            if let Some(slot) = panel.get_mut(f) {
                *slot = p.id as f64;
            }
        }
    }
    fields.push(Field {
        key: "panels".into(),
        label: "panels".into(),
        unit: String::new(),
        scale: 1.0,
        shape,
        per: Per::Face,
        categorical: true,
        values: panel,
    });
    design
        .seams
        .iter()
        .enumerate()
        .map(|(k, m)| SeamLine {
            label: pattern
                .seams
                .get(k)
                .map_or_else(|| k.to_string(), |s| s.label.clone()),
            colour: k,
            shape,
            vertices: m.sewn_vertices.clone(),
            closed: m.closed,
        })
        .collect()
}

/// Writes rendered outputs into `dir` (created if missing), each atomically,
/// after checking that all of them can be written ([`write_set`]).
pub fn write_rendered(dir: &Path, rendered: Rendered) -> Result<ExportSummary, ExportError> {
    std::fs::create_dir_all(dir).map_err(|source| ExportError::CreateDir {
        path: dir.to_owned(),
        source,
    })?;
    let mut summary = rendered.summary;
    summary.files = write_set(dir, &rendered.files)?;
    Ok(summary)
}

/// Renders and writes one export run into `dir`.
pub fn export_to_dir(
    dir: &Path,
    input: &ExportInput,
    params: &ExportParams,
) -> Result<ExportSummary, ExportError> {
    write_rendered(dir, render(input, params)?)
}

#[cfg(test)]
mod tests {
    use super::super::pattern::tests::pillow;
    use super::*;
    use formwork_mesh::primitives::icosphere;

    fn input<'a>(
        pattern: &'a PatternInput,
        target: &'a TriMesh,
        predicted: Option<Predicted<'a>>,
    ) -> ExportInput<'a> {
        ExportInput {
            name: "pillow",
            pattern,
            target,
            predicted,
            stability: &[],
            up: None,
            metrics: &[],
            plan: None,
            design: None,
            panel_study: &[],
            statics: None,
        }
    }

    #[test]
    fn writes_every_file_and_lists_them() {
        let dir = tempfile::tempdir().unwrap();
        let pat = pillow();
        let target = icosphere(0.1, 1);
        let mut pred = target.clone();
        pred.positions.iter_mut().for_each(|p| p.z *= 1.1);
        let stretches = vec![[1.05, 0.9]; pred.faces.len()];
        let tensions = vec![10.0; pred.faces.len()];
        let predicted = Predicted {
            mesh: &pred,
            stretches: &stretches,
            tensions: &tensions,
        };
        let summary = export_to_dir(
            dir.path(),
            &input(&pat, &target, Some(predicted)),
            &ExportParams::default(),
        )
        .unwrap();
        let names: Vec<String> = summary
            .files
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        assert_eq!(
            names,
            [
                "patterns.svg",
                "patterns.dxf",
                "predicted.ply",
                "predicted.obj",
                "predicted.glb",
                "report.html"
            ]
        );
        assert_eq!(summary.wrinkled_faces, Some(pred.faces.len()));
        let [mean, max] = summary.deviation_m.unwrap();
        assert!(
            mean > 0.0 && max <= 0.01 + 1e-12 && max > 0.005,
            "{mean} {max}"
        );
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            6,
            "no temporary files left"
        );
    }

    #[test]
    fn the_statics_map_colours_the_target_in_the_report() {
        let pat = pillow();
        let target = icosphere(0.1, 1);
        let unbalanced: Vec<f64> = (0..target.positions.len()).map(|v| v as f64).collect();
        let rendered = render(
            &ExportInput {
                statics: Some(&unbalanced),
                ..input(&pat, &target, None)
            },
            &ExportParams::default(),
        )
        .unwrap();
        let html = rendered
            .files
            .iter()
            .find(|(name, _)| *name == "report.html")
            .map(|(_, html)| String::from_utf8_lossy(html).into_owned())
            .unwrap();
        assert!(html.contains("\"key\":\"statics\""), "no statics field");
        assert!(html.contains("unbalanced load (statics)"));
        let without = render(&input(&pat, &target, None), &ExportParams::default()).unwrap();
        let html_without = String::from_utf8_lossy(&without.files.last().unwrap().1).into_owned();
        assert!(!html_without.contains("\"key\":\"statics\""));

        let short = vec![1.0; 3];
        let err = render(
            &ExportInput {
                statics: Some(&short),
                ..input(&pat, &target, None)
            },
            &ExportParams::default(),
        )
        .err()
        .unwrap();
        assert!(err.is_invalid_input());
        assert!(
            err.to_string().contains("statics map has 3 entries"),
            "{err}"
        );
    }

    #[test]
    fn bad_input_writes_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let mut pat = pillow();
        pat.seams[0].sides[0].vertices = vec![0, 2];
        let target = icosphere(0.1, 0);
        let err = export_to_dir(
            dir.path(),
            &input(&pat, &target, None),
            &ExportParams::default(),
        )
        .unwrap_err();
        assert!(err.is_invalid_input(), "{err}");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);

        let pat = pillow();
        let short = vec![[1.0, 1.0]; 3];
        let tensions = vec![1.0; target.faces.len()];
        let predicted = Predicted {
            mesh: &target,
            stretches: &short,
            tensions: &tensions,
        };
        let err = export_to_dir(
            dir.path(),
            &input(&pat, &target, Some(predicted)),
            &ExportParams::default(),
        )
        .unwrap_err();
        assert!(
            err.to_string()
                .contains("principal stretches has 3 entries"),
            "{err}"
        );
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    fn unwritable_directory_is_an_io_error_naming_the_path() {
        let dir = tempfile::tempdir().unwrap();
        let blocker = dir.path().join("file");
        std::fs::write(&blocker, "x").unwrap();
        let pat = pillow();
        let target = icosphere(0.1, 0);
        let err = export_to_dir(
            &blocker.join("out"),
            &input(&pat, &target, None),
            &ExportParams::default(),
        )
        .unwrap_err();
        assert!(!err.is_invalid_input());
        assert!(err.to_string().contains("nothing was written"), "{err}");
    }

    #[test]
    fn directory_in_the_way_of_the_last_file_writes_nothing() {
        let dir = tempfile::tempdir().unwrap();
        // report.html is the last file without a plan; a directory there used to
        // fail the third write after two patterns were on disk.
        std::fs::create_dir(dir.path().join("report.html")).unwrap();
        let pat = pillow();
        let target = icosphere(0.1, 0);
        let err = export_to_dir(
            dir.path(),
            &input(&pat, &target, None),
            &ExportParams::default(),
        )
        .unwrap_err();
        let msg = err.to_string();
        assert!(
            msg.starts_with("cannot write")
                && msg.contains("report.html")
                && msg.ends_with("(nothing was written)"),
            "{msg}"
        );
        let left: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(left, ["report.html"], "nothing else written: {left:?}");
    }
}
