//! `formwork plan --fill-head M` and `--max-fill-head M`: the head reaches the forward
//! model's load, plan.json and the report; the plan's `statics` figures are the ones
//! `formwork statics` prints for the same target, orientation and head, and its map
//! is in the report.

use crate::support::export::{egg, plan_small};
use crate::support::plan::{planned, small};
use formwork::plan::{FillHead, PlanOptions, DECISIVE_SHARE};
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
fn max_fill_head_proposes_the_smallest_head_that_balances_enough_and_keeps_it_when_decisive() {
    check_choice(DECISIVE_SHARE);
}

#[test]
fn a_proposed_head_is_compared_with_none_and_kept_only_if_it_helps() {
    check_choice(0.0);
}

/// A plan that chooses its head within 0.4 m, a proposal kept without
/// comparing searches when its unbalanced area is at most `decisive_share` of
/// no head's: the statics' rule, the comparison's rule and the head every solve
/// used.
fn check_choice(decisive_share: f64) {
    let dir = tempfile::tempdir().unwrap();
    let model = egg(dir.path());
    let v = plan(
        &model,
        &dir.path().join("plan"),
        FillHead::Choose {
            max_m: 0.4,
            decisive_share,
        },
    );
    let choice = &v["fill_head_choice"];
    let head = choice["fill_head_m"].as_f64().unwrap();
    assert_eq!(v["physics"]["fill_head_m"].as_f64().unwrap(), head);
    assert_eq!(v["statics"]["fill_head_m"].as_f64().unwrap(), head);
    let statics = &choice["statics"];
    let proposed = statics["fill_head_m"].as_f64().unwrap();
    let tried = statics["tried"].as_array().unwrap();
    let threshold = statics["threshold"].as_f64().unwrap();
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
    assert_eq!(heads.len(), 5);
    if statics["reached"].as_bool().unwrap() {
        let first = tried.iter().position(|t| area(t) < threshold).unwrap();
        assert_eq!(heads[first], proposed);
    } else {
        assert!(tried.iter().all(|t| area(t) >= threshold));
        let best = tried.iter().map(area).fold(f64::INFINITY, f64::min);
        let at = tried
            .iter()
            .find(|t| t["fill_head_m"].as_f64().unwrap() == proposed)
            .unwrap();
        assert_eq!(area(at), best);
    }
    // A decisive proposal (most of the unbalanced area balanced) is kept as
    // is; any other head is compared with none and kept only when its search
    // wins; the written design is the kept search's.
    let compared = &choice["compared"];
    let area_at = |h: f64| {
        area(
            tried
                .iter()
                .find(|t| t["fill_head_m"].as_f64().unwrap() == h)
                .unwrap(),
        )
    };
    if proposed == 0.0 || area_at(proposed) <= decisive_share * area_at(0.0) {
        assert!(compared.is_null(), "{choice}");
        assert_eq!(head, proposed);
        return;
    }
    assert_eq!(compared["head_m"].as_f64().unwrap(), proposed);
    let kept = compared["kept"].as_bool().unwrap();
    assert_eq!(head, if kept { proposed } else { 0.0 }, "{choice}");
    let side = if kept {
        "objective_with_head"
    } else {
        "objective_without_head"
    };
    assert_eq!(
        v["objective"]["final"].as_f64().unwrap(),
        compared[side].as_f64().unwrap(),
        "{choice}"
    );
    let max = |k: &str| compared[k].as_f64().unwrap();
    if kept {
        assert!(
            max("max_rel_with_head") <= max("max_rel_without_head"),
            "{choice}"
        );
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
