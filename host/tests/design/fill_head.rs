//! `formwork plan --fill-head M` and `--max-fill-head M`: the head reaches the forward
//! model's load, plan.json and the report; the plan's `statics` figures are the ones
//! `formwork statics` prints for the same target, orientation and head, and its map
//! is in the report.

use crate::support::export::{egg, plan_small};
use crate::support::plan::{planned, small};
use formwork::plan::{FillHead, PlanOptions};
use std::process::Command;

/// The small plan of one start with `fill_head`.
fn plan(model: &std::path::Path, out: &std::path::Path, fill_head: FillHead) -> serde_json::Value {
    let options = PlanOptions {
        starts: 1,
        fill_head,
        ..small()
    };
    planned(model, &options, out)
}

#[test]
fn a_given_head_reaches_plan_json_and_the_statics_agree_with_formwork_statics() {
    let dir = tempfile::tempdir().unwrap();
    let model = egg(dir.path());
    let out = dir.path().join("plan");
    let v = plan(&model, &out, FillHead::Given(0.2));
    assert_eq!(v["physics"]["fill_head_m"], 0.2);
    assert_eq!(v["statics"]["fill_head_m"], 0.2);
    assert!(v["fill_head_choice"].is_null());
    let rig: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("plan.json")).unwrap()).unwrap();
    assert_eq!(rig["schema_version"], 3);
    let head = rig["fill"]["fill_head_m"].as_f64().unwrap();
    assert!((head - 0.2).abs() < 1e-9, "plan.json fill_head_m {head}");
    // The liquid surface stands the head above the highest suspension point.
    let top = (rig["suspension"]["points_m"].as_array().unwrap().iter())
        .map(|p| p[2].as_f64().unwrap())
        .fold(f64::NEG_INFINITY, f64::max);
    let level = rig["fill"]["level_m"].as_f64().unwrap();
    assert!((level - top - 0.2).abs() < 1e-6, "level {level}, top {top}");
    // The report colours the target with the statics map.
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(
        html.contains("\"key\":\"statics\""),
        "no statics map in report.html"
    );

    let up = &v["orientation"]["up"];
    let up = format!("{},{},{}", up[0], up[1], up[2]);
    let o = Command::new(env!("CARGO_BIN_EXE_formwork"))
        .arg("--json")
        .arg("statics")
        .arg(&model)
        .args([
            "--resolution",
            "300",
            "--fill-head",
            "0.2",
            "--up",
            &up,
            "--out",
        ])
        .arg(dir.path().join("statics"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for key in [
        "unbalanced_area_fraction",
        "unbalanced_load_fraction",
        "max_unbalanced_pa",
        "pressure_floor_pa",
        "fill_head_m",
    ] {
        let (a, b) = (
            v["statics"][key].as_f64().unwrap(),
            s[key].as_f64().unwrap(),
        );
        assert!(
            (a - b).abs() <= 1e-3 * a.abs().max(b.abs()).max(1e-3),
            "{key}: plan {a}, statics {b}"
        );
    }
}

#[test]
fn max_fill_head_takes_the_smallest_head_that_balances_enough() {
    let dir = tempfile::tempdir().unwrap();
    let model = egg(dir.path());
    let v = plan(
        &model,
        &dir.path().join("plan"),
        FillHead::Choose { max_m: 0.4 },
    );
    let choice = &v["fill_head_choice"];
    let head = choice["fill_head_m"].as_f64().unwrap();
    assert_eq!(v["physics"]["fill_head_m"].as_f64().unwrap(), head);
    let tried = choice["tried"].as_array().unwrap();
    let threshold = choice["threshold"].as_f64().unwrap();
    let area = |t: &serde_json::Value| t["unbalanced_area_fraction"].as_f64().unwrap();
    let heads: Vec<f64> = tried
        .iter()
        .map(|t| t["fill_head_m"].as_f64().unwrap())
        .collect();
    assert!(
        heads.windows(2).all(|w| w[0] < w[1]) && heads[0] == 0.0,
        "{heads:?}"
    );
    assert!(heads.iter().all(|&h| h <= 0.4));
    if choice["reached"].as_bool().unwrap() {
        assert_eq!(*heads.last().unwrap(), head);
        assert!(area(tried.last().unwrap()) < threshold);
        assert!(tried[..tried.len() - 1]
            .iter()
            .all(|t| area(t) >= threshold));
    } else {
        assert_eq!(heads.len(), 5);
        let best = tried.iter().map(area).fold(f64::INFINITY, f64::min);
        let at = tried
            .iter()
            .find(|t| t["fill_head_m"].as_f64().unwrap() == head)
            .unwrap();
        assert_eq!(area(at), best);
    }
}

#[test]
fn a_negative_or_doubled_head_is_a_usage_error() {
    let dir = tempfile::tempdir().unwrap();
    let model = egg(dir.path());
    for extra in [
        &["--fill-head", "-0.1"][..],
        &["--max-fill-head", "inf"][..],
        &["--fill-head", "0.1", "--max-fill-head", "0.2"][..],
    ] {
        let o = plan_small(&model, &dir.path().join("bad"), extra);
        assert_eq!(
            o.status.code(),
            Some(2),
            "{extra:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(!dir.path().join("bad").exists());
    }
}
