use super::*;
use crate::fixtures::{ring_plan, with_cable, with_plane};

/// A small but complete plan: two strings, one plane, one cable.
fn fixture() -> RigPlan {
    with_cable(with_plane(ring_plan(2)))
}

#[test]
fn plan_round_trips_through_json_exactly() {
    let plan = fixture().seal();
    let back = RigPlan::from_json(&plan.to_json()).unwrap();
    assert_eq!(back, plan);
    assert!(plan.checksum.starts_with("fnv1a64:") && plan.checksum.len() == 24);
}

#[test]
fn awkward_floats_survive_the_round_trip_and_keep_the_checksum() {
    // Values whose shortest decimal form needs 17 digits would break the checksum if
    // parsing were off by one ulp.
    let mut plan = fixture();
    plan.strings[0].unloaded_length_m = 0.1 + 0.2;
    plan.strings[1].tension_by_fill_n[3] = Some(std::f64::consts::PI * 1e-7);
    let plan = plan.seal();
    assert_eq!(RigPlan::from_json(&plan.to_json()).unwrap(), plan);
}

#[test]
fn reformatting_keeps_the_checksum() {
    let plan = fixture().seal();
    let compact = serde_json::to_string(&plan).unwrap();
    assert_eq!(RigPlan::from_json(&compact).unwrap(), plan);
}

#[test]
fn changed_value_is_refused_with_a_checksum_error() {
    let text = fixture().seal().to_json();
    let edited = text.replacen("\"tension_full_n\": 20.0", "\"tension_full_n\": 21.0", 1);
    assert_ne!(edited, text, "the edit must hit");
    let err = RigPlan::from_json(&edited).unwrap_err();
    assert!(matches!(err, PlanError::Checksum { .. }), "{err}");
    assert!(err.to_string().contains("checksum mismatch"));
}

#[test]
fn unknown_schema_version_is_refused_before_field_errors() {
    let mut value: serde_json::Value = serde_json::from_str(&fixture().seal().to_json()).unwrap();
    value["schema_version"] = 7.into();
    value["some_future_field"] = true.into();
    let err = RigPlan::from_json(&value.to_string()).unwrap_err();
    assert!(
        matches!(
            err,
            PlanError::UnknownVersion {
                found: 7,
                supported: 3
            }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("schema version 7"));
}

#[test]
fn an_older_schema_version_is_refused_naming_both_versions() {
    let mut value: serde_json::Value = serde_json::from_str(&fixture().seal().to_json()).unwrap();
    value["schema_version"] = 2.into();
    value["fill"]
        .as_object_mut()
        .unwrap()
        .remove("pour_rate_m3_s");
    let err = RigPlan::from_json(&value.to_string()).unwrap_err();
    let text = err.to_string();
    assert!(
        text.contains("schema version 2") && text.contains("reads version 3"),
        "{text}"
    );
    assert!(text.contains("write the plan again"), "{text}");
}

#[test]
fn a_pour_rate_that_is_not_positive_is_refused() {
    let mut plan = fixture();
    plan.fill.pour_rate_m3_s = 0.0;
    let issues = plan.check();
    assert!(
        issues.iter().any(|i| i.field == "fill.pour_rate_m3_s"),
        "{issues:?}"
    );
    assert!((fixture().fill.planned_fill_rate_per_s().unwrap() - 1.0).abs() < 1e-12);
}

#[test]
fn missing_version_and_malformed_json_are_refused() {
    let err = RigPlan::from_json("{\"model\": {}}").unwrap_err();
    assert!(err.to_string().contains("schema_version: missing"), "{err}");
    let err = RigPlan::from_json("{\"schema_version\": 1,").unwrap_err();
    assert!(matches!(err, PlanError::Syntax(_)), "{err}");
}

#[test]
fn unknown_field_is_refused() {
    let mut value: serde_json::Value = serde_json::from_str(&fixture().seal().to_json()).unwrap();
    value["strings"][0]["colour"] = "red".into();
    let err = RigPlan::from_json(&value.to_string()).unwrap_err();
    assert!(err.to_string().contains("colour"), "{err}");
}

#[test]
fn content_problems_are_all_named_by_path() {
    let mut plan = fixture();
    plan.strings[1].id = "S1".into();
    plan.strings[0].unloaded_length_m = -0.1;
    plan.strings[0].tension_by_fill_n[2] = Some(-1.0);
    plan.frame.d = [0.0, 0.0, 2.0];
    plan.planes[0].extent_m.reverse();
    let err = RigPlan::from_json(&plan.seal().to_json()).unwrap_err();
    let PlanError::Invalid(issues) = &err else {
        panic!("expected Invalid, got {err}");
    };
    let fields: Vec<&str> = issues.iter().map(|i| i.field.as_str()).collect();
    for f in [
        "strings[1].id",
        "strings[0].unloaded_length_m",
        "strings[0].tension_by_fill_n[2]",
        "frame.d",
        "planes[0].extent_m",
    ] {
        assert!(fields.contains(&f), "{f} not in {fields:?}");
    }
}

#[test]
fn non_finite_values_are_caught_before_they_reach_a_file() {
    // JSON has no NaN: serde would write `null`, which no reader accepts.
    let mut plan = fixture();
    plan.strings[0].tension_by_fill_n[2] = Some(f64::NAN);
    plan.suspension.points_m[1][2] = f64::INFINITY;
    let fields: Vec<String> = plan.check().into_iter().map(|i| i.field).collect();
    assert_eq!(
        fields,
        ["suspension.points_m[1]", "strings[0].tension_by_fill_n[2]"]
    );
    let dir = tempfile::tempdir().unwrap();
    assert!(plan.save(&dir.path().join("p.json")).is_err());
}

#[test]
fn save_writes_a_loadable_sealed_plan_and_refuses_bad_content() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("plan.json");
    fixture().save(&path).unwrap();
    let loaded = RigPlan::load(&path).unwrap();
    assert_eq!(loaded, fixture().seal());

    let mut bad = fixture();
    bad.fill.density_kg_m3 = 0.0;
    let other = dir.path().join("bad.json");
    assert!(matches!(bad.save(&other), Err(PlanError::Invalid(_))));
    assert!(!other.exists());
}

#[test]
fn load_errors_name_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("plan.json");
    std::fs::write(&path, "[]").unwrap();
    let msg = RigPlan::load(&path).unwrap_err().to_string();
    assert!(msg.contains("plan.json"), "{msg}");
    let msg = RigPlan::load(&dir.path().join("absent.json"))
        .unwrap_err()
        .to_string();
    assert!(msg.contains("absent.json"), "{msg}");
}

#[test]
fn expected_tension_interpolates_the_fill_table() {
    let s = &fixture().strings[0];
    let t = s.tension_by_fill_n.map(Option::unwrap);
    let e = |f: f64| s.expected_tension_n(f).unwrap();
    assert_eq!(e(0.0), 0.0);
    assert!((e(0.05) - 0.5 * t[0]).abs() < 1e-12);
    assert!((e(0.45) - 0.5 * (t[3] + t[4])).abs() < 1e-12);
    assert_eq!(e(1.0), t[9]);
    assert_eq!(e(3.0), t[9]);
    for f in [0.0, 0.05, 0.45, 1.0, 3.0] {
        assert!((s.bridged_tension_n(f) - e(f)).abs() < 1e-12, "{f}");
    }
}

#[test]
fn a_level_not_computed_has_no_expectation_next_to_it_and_is_bridged() {
    let mut plan = fixture();
    plan.strings[0].tension_by_fill_n[1] = None;
    let plan = plan.seal();
    let text = plan.to_json();
    assert!(text.contains("null"), "{text}");
    let back = RigPlan::from_json(&text).unwrap();
    assert_eq!(back, plan);
    let s = &back.strings[0];
    let t = |k: usize| s.tension_by_fill_n[k].unwrap();
    // 20 % is missing: the segments 10–20 % and 20–30 % have no expectation.
    let near = |a: Option<f64>, b: f64| a.is_some_and(|a| (a - b).abs() < 1e-12);
    assert!(near(s.expected_tension_n(0.05), 0.5 * t(0)));
    assert!(near(s.expected_tension_n(0.1), t(0)));
    assert_eq!(s.expected_tension_n(0.15), None);
    assert_eq!(s.expected_tension_n(0.25), None);
    assert!(near(s.expected_tension_n(0.3), t(2)));
    assert!(near(s.expected_tension_n(0.35), 0.5 * (t(2) + t(3))));
    // The bridge runs straight from 10 % to 30 %.
    assert!(near(Some(s.bridged_tension_n(0.2)), 0.5 * (t(0) + t(2))));
    assert!(near(Some(s.bridged_tension_n(0.3)), t(2)));
}

#[test]
fn a_missing_full_fill_tension_is_refused() {
    let mut plan = fixture();
    plan.strings[1].tension_by_fill_n[9] = None;
    let err = RigPlan::from_json(&plan.seal().to_json()).unwrap_err();
    assert!(
        err.to_string().contains("strings[1].tension_by_fill_n[9]"),
        "{err}"
    );
}

#[test]
fn plan_id_follows_the_content() {
    let a = fixture().seal();
    let mut b = fixture();
    b.strings[0].unloaded_length_m += 1e-6;
    let b = b.seal();
    assert_ne!(a.plan_id(), 0);
    assert_ne!(a.plan_id(), b.plan_id());
    assert_eq!(a.plan_id(), fixture().plan_id());
}
