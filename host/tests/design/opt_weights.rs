//! `formwork plan --weight TERM=W`: the weights reach the objective the plan
//! reports (its written objective is the weighted sum of its written terms), and
//! an unknown term or a negative weight is a usage error; `--deviation-power P`
//! makes the written deviation term the power mean of the written distances.

use crate::support::export::{egg, plan_small};
use formwork::model::Design;

/// [`plan_small`] with one start.
fn plan(model: &std::path::Path, out: &std::path::Path, extra: &[&str]) -> std::process::Output {
    plan_small(model, out, &[&["--starts", "1"][..], extra].concat())
}

/// The written objective of report `v` recomputed from its terms and weights.
fn weighted_sum(v: &serde_json::Value) -> f64 {
    let o = &v["objective"];
    [
        "deviation",
        "stability",
        "seam_length",
        "seam_smoothness",
        "span",
    ]
    .iter()
    .map(|t| o["weights"][t].as_f64().unwrap() * o["written_terms"][t].as_f64().unwrap())
    .sum()
}

#[test]
fn given_weights_are_the_objective_s() {
    let dir = tempfile::tempdir().unwrap();
    let model = egg(dir.path());
    let run = |name: &str, extra: &[&str]| {
        let o = plan(&model, &dir.path().join(name), extra);
        assert!(
            o.status.success(),
            "stderr: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        serde_json::from_slice::<serde_json::Value>(&o.stdout).expect("one JSON object")
    };
    let paper = run("paper", &[]);
    let w = &paper["objective"]["weights"];
    assert_eq!(w["deviation"], 0.005);
    assert_eq!(w["stability"], 0.05);
    assert_eq!(w["seam_length"], 1.0);
    assert_eq!(w["seam_smoothness"], 0.03);
    assert_eq!(w["span"], 0.005);
    assert_eq!(paper["objective"]["deviation_power"], 2.0);
    let given = run(
        "given",
        &["--weight", "stability=0", "--weight", "deviation=0.02"],
    );
    let w = &given["objective"]["weights"];
    assert_eq!(w["deviation"], 0.02);
    assert_eq!(w["stability"], 0.0);
    assert_eq!(w["span"], 0.005);
    for v in [&paper, &given] {
        let written = v["objective"]["written"].as_f64().unwrap();
        let sum = weighted_sum(v);
        assert!(
            (written - sum).abs() <= 1e-9 * written.abs().max(1e-12),
            "written {written} against Σ w·M {sum}"
        );
    }
    assert!(
        given["objective"]["written_terms"]["stability"]
            .as_f64()
            .unwrap()
            > 0.0,
        "a weight of 0 drops the term from the objective, not from the report"
    );
}

#[test]
fn an_unknown_term_or_a_negative_weight_is_a_usage_error() {
    let dir = tempfile::tempdir().unwrap();
    let model = egg(dir.path());
    for (arg, says) in [
        ("stiffness=1", "unknown term \"stiffness\""),
        ("span=-1", "weight of span must be finite and at least 0"),
        ("span", "expected TERM=W"),
        ("span=NaN", "weight of span must be finite"),
    ] {
        let o = plan(&model, &dir.path().join("out"), &["--weight", arg]);
        assert_eq!(o.status.code(), Some(2), "{arg}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(says), "{arg}: {err}");
        assert!(!dir.path().join("out").exists(), "{arg}: nothing written");
    }
}

/// The written design's distances to the target, m (predicted.ply's
/// `deviation`), and the target's bounding-box diagonal, m (design.json).
fn written_distances(out: &std::path::Path) -> (Vec<f64>, f64) {
    let ply = std::fs::read_to_string(out.join("predicted.ply")).unwrap();
    let (header, body) = ply.split_once("end_header\n").unwrap();
    let n: usize = header
        .lines()
        .find_map(|l| l.strip_prefix("element vertex "))
        .unwrap()
        .parse()
        .unwrap();
    let r = body
        .lines()
        .take(n)
        .map(|l| l.split_whitespace().nth(3).unwrap().parse().unwrap())
        .collect();
    let diag = Design::load(&out.join("design.json"))
        .unwrap()
        .mesh
        .to_trimesh()
        .diag();
    (r, diag)
}

#[test]
fn a_deviation_power_makes_the_term_the_power_mean_of_the_distances() {
    let dir = tempfile::tempdir().unwrap();
    let model = egg(dir.path());
    let out = dir.path().join("p8");
    let o = plan(&model, &out, &["--deviation-power", "8"]);
    assert!(
        o.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("one JSON object");
    assert_eq!(v["objective"]["deviation_power"], 8.0);
    let written = v["objective"]["written_terms"]["deviation"]
        .as_f64()
        .unwrap();
    let (r, diag) = written_distances(&out);
    let n = r.len() as f64;
    let mean8 = r.iter().map(|d| d.powi(8)).sum::<f64>() / n;
    let expected = n * mean8.powf(0.25) / (diag * diag);
    let sum_sq = r.iter().map(|d| d * d).sum::<f64>() / (diag * diag);
    assert!(
        (written - expected).abs() <= 1e-6 * expected,
        "written M̃_d {written} against N·(mean r⁸)^¼/D² {expected} (Σr²/D² {sum_sq})"
    );
    assert!(
        written > 1.05 * sum_sq,
        "{written} hardly above Σr²/D² {sum_sq}"
    );
}

#[test]
fn a_deviation_power_below_2_is_a_usage_error() {
    let dir = tempfile::tempdir().unwrap();
    let model = egg(dir.path());
    for arg in ["1", "NaN", "inf", "two"] {
        let o = plan(&model, &dir.path().join("out"), &["--deviation-power", arg]);
        assert_eq!(o.status.code(), Some(2), "{arg}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("deviation power"), "{arg}: {err}");
        assert!(!dir.path().join("out").exists(), "{arg}: nothing written");
    }
}
