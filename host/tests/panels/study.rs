//! The panel study of a plan (`formwork plan --panel-study`): each fresh row is
//! the design a plain plan at that panel count writes, each split row the
//! design the split step makes from a plain plan one count below; a count out
//! of range is the command line's usage error.

use crate::support::plan::{at_resolution, plan as run, planned};
use formwork::mesh::primitives;
use formwork::mesh::write::{encode, Encoding};
use formwork::plan::{split_row, PlanOptions, Quiet};
use serde_json::Value;
use std::path::Path;
use std::process::Command;

/// The options of a plan of `model` on a small budget (one start, 3
/// iterations, about 500 working vertices, no supports, no pour or robustness
/// check) at `panels`, with the study over `study`.
fn options(panels: usize, study: &[usize]) -> PlanOptions {
    let options = PlanOptions {
        supports: None,
        starts: 1,
        rescue_starts: 0,
        iterations: 3,
        pour_steps: 0,
        robustness_density: 0.0,
        robustness_level: 0.0,
        panels,
        panel_study: study.to_vec(),
        ..PlanOptions::default()
    };
    at_resolution(500, options)
}

/// [`options`] planned: the report.
fn plan(model: &Path, out: &Path, panels: usize, study: &[usize]) -> Value {
    planned(model, &options(panels, study), out)
}

/// The figures of a study row but its wall time.
fn figures(row: &Value) -> Value {
    let mut row = row.clone();
    row.as_object_mut().unwrap().remove("seconds");
    row
}

#[test]
fn each_study_row_is_the_plain_plan_at_its_count() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("egg.obj");
    let mut egg = primitives::icosphere(0.15, 3);
    for p in &mut egg.positions {
        p.z *= 1.4;
    }
    std::fs::write(&model, encode(&egg, Encoding::Obj)).unwrap();
    // 3 and 4: fresh rows at both, and 4 again by splitting the 3 design.
    // The plan itself at 4 panels is the plain plan the row at 4 must equal.
    let study = plan(&model, &dir.path().join("study"), 4, &[3, 4]);
    let rows = study["panel_study"].as_array().expect("panel_study rows");
    assert_eq!(rows.len(), 3, "{rows:?}");
    let plain = &study;
    let row = &rows[1];
    eprintln!("{row}");
    assert_eq!(row["origin"]["kind"], "fresh");
    assert_eq!(row["requested"], 4);
    assert_eq!(row["panels"], plain["panels"]);
    assert_eq!(row["panels"], 4);
    assert_eq!(row["seams"], plain["seams"]["count"]);
    assert_eq!(row["seam_length_m"], plain["seams"]["total_length_m"]);
    assert_eq!(
        row["max_fairness_error_m"],
        plain["seams"]["max_fairness_error_m"]
    );
    assert_eq!(row["deviation"], plain["deviation"]["final"]);
    assert_eq!(row["wrinkle_area_fraction"], plain["wrinkle_area_fraction"]);
    assert_eq!(rows[0]["requested"], 3);
    assert!(rows[0]["seam_length_m"].as_f64().unwrap() > 0.0);
    // The split row is the design the split step makes from the plain plan
    // at 3 panels: one panel more, the same figures.
    let split = &rows[2];
    eprintln!("{split}");
    assert_eq!(split["origin"]["kind"], "split");
    assert_eq!(split["origin"]["from"], 3);
    assert_eq!(split["requested"], 4);
    assert_eq!(split["panels"], 4);
    let three = run(&model, false, &options(3, &[]), &dir.path().join("three")).unwrap();
    assert_eq!(three.json["panels"], 3);
    let parent = three.written.expect("the plain plan's written design");
    let direct = split_row(&parent, &Quiet).unwrap();
    assert_eq!(
        figures(split),
        figures(&serde_json::to_value(&direct).unwrap())
    );
    let share = split["origin"]["deviation_share"].as_f64().unwrap();
    assert!(share > 0.0 && share <= 1.0, "{share}");
    // The report shows the study: its table has a row per count, and the plot
    // a point per count.
    let html = std::fs::read_to_string(dir.path().join("study/report.html")).unwrap();
    let start = html.find("<h2>Panel count</h2>").expect("study section") + 4;
    let rest = &html[start..];
    let section = &rest[..rest.find("<h2>").unwrap_or(rest.len())];
    assert_eq!(section.matches("<tr").count(), 1 + rows.len(), "{section}");
    assert!(section.contains("<svg class=\"study\""));
}

#[test]
fn a_study_count_out_of_range_is_a_usage_error() {
    let o = Command::new(env!("CARGO_BIN_EXE_formwork"))
        .args(["plan", "--panel-study", "4,0", "x.obj"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
}
