//! End to end through the command line, exactly as docs/rig.md's "From a model to a
//! set rig" runs it: `formwork plan` on the default model writes plan.json →
//! `formwork rig layout plan.json --write rig.toml` → `hil_sim` on that rig, linked
//! at a path → `formwork rig apply` → `formwork rig status --json` shows every device
//! Holding at the length plan.json asks for.
//!
//! `plan` runs at 1000 working vertices with a token optimization and at most one
//! string so that it takes seconds, and keeps a string that does not make the
//! deviation worse (`--string-min-improvement 0`; on the bean the heuristic's string
//! lowers it by about 12 %), so that the rig has a winch to set however the default
//! thresholds move. The checks hold for whatever supports the plan has — winches and
//! actuators alike — and the test fails, saying so, only when it has none.

use std::process::Command;

use formwork_rig::description::RigDescription;
use formwork_rig::plan::RigPlan;
use formwork_tests::{bin, HilSim, Outcome};

/// The `formwork plan` flags of docs/rig.md's flow.
const PLAN_FLAGS: [&str; 24] = [
    "--resolution",
    "1000",
    "--panels",
    "2",
    "--starts",
    "1",
    "--iterations",
    "0",
    "--forward-solves",
    "1",
    "--max-strings",
    "1",
    "--string-min-improvement",
    "0",
    "--max-planes",
    "0",
    "--max-cables",
    "0",
    "--support-iterations",
    "0",
    "--support-forward-solves",
    "1",
    "--out",
    "cast",
];

#[test]
fn plan_then_layout_then_apply_then_status_on_the_simulated_rig() {
    let dir = tempfile::tempdir().unwrap();
    // Every `formwork` command runs in the directory with docs/rig.md's relative paths.
    let run = |args: &[&str]| -> Outcome {
        Command::new(bin("formwork"))
            .current_dir(dir.path())
            .args(args)
            .output()
            .expect("run formwork")
            .into()
    };

    let planned = run(&[&["plan"], PLAN_FLAGS.as_slice(), &["--json"]].concat());
    planned.ok();
    let plan = RigPlan::load(&dir.path().join("cast/plan.json"))
        .unwrap_or_else(|e| panic!("{e}\n{:#}", planned.json));
    assert!(
        planned.json["files"]
            .as_array()
            .unwrap()
            .iter()
            .any(|f| f == "cast/plan.json"),
        "plan lists plan.json among its files: {:#}",
        planned.json["files"]
    );
    // What the rig sets, by support id: a string's unloaded length, a plane's height.
    let supports: Vec<(&str, f64)> = plan
        .strings
        .iter()
        .map(|s| (s.id.as_str(), s.unloaded_length_m))
        .chain(
            plan.planes
                .iter()
                .map(|q| (q.id.as_str(), q.height_above_base_m)),
        )
        .collect();
    assert!(
        !supports.is_empty(),
        "`formwork plan {}` placed neither a string nor a plane on the default model, so \
         the rig has nothing to set and the flow cannot be tested: the support rules \
         changed, pick flags that keep a support. Attempts: {:#}",
        PLAN_FLAGS.join(" "),
        planned.json["supports"]["attempts"]
    );
    let figures = &planned.json["supports"]["figures"];
    assert_eq!(
        (
            figures["strings"].as_array().map(Vec::len),
            figures["planes"].as_array().map(Vec::len)
        ),
        (Some(plan.strings.len()), Some(plan.planes.len())),
        "the report's supports are plan.json's: {figures:#}"
    );

    let laid_out = run(&["rig", "layout", "cast/plan.json", "--write", "rig.toml"]);
    let summary = format!(
        "{} winches, {} actuators",
        plan.strings.len(),
        plan.planes.len()
    );
    assert!(
        laid_out.code == Some(0) && laid_out.stdout.contains(&summary),
        "{}{}",
        laid_out.stdout,
        laid_out.stderr
    );

    let sim = HilSim::start(
        dir.path(),
        &dir.path().join("rig.toml"),
        Some(&dir.path().join("cast/plan.json")),
        &["--link", dir.path().join("rig-bus").to_str().unwrap()],
    );
    let applied = run(&[
        "rig",
        "apply",
        "cast/plan.json",
        "--rig",
        "rig.toml",
        "--port",
        "rig-bus",
    ]);
    assert_eq!(
        applied.code,
        Some(0),
        "{}{}",
        applied.stdout,
        applied.stderr
    );

    let status = run(&[
        "rig",
        "status",
        "--rig",
        "rig.toml",
        "--port",
        "rig-bus",
        "--plan",
        "cast/plan.json",
        "--json",
    ]);
    status.ok();
    let devices = status.devices();
    assert_eq!(devices.len(), supports.len(), "{:#}", status.json);
    let tolerance = RigDescription::load(&dir.path().join("rig.toml"))
        .unwrap()
        .motion
        .verify_tolerance_m;
    let plan_id = format!("{:#010x}", plan.plan_id());
    // Against plan.json itself, not against what status reads as planned; one device
    // per support, in whatever order the rig lists them.
    for (id, length) in &supports {
        let serving: Vec<_> = devices.iter().filter(|d| d["support"] == *id).collect();
        let [d] = serving.as_slice() else {
            panic!(
                "{id}: served by {} devices: {:#}",
                serving.len(),
                status.json
            );
        };
        assert_eq!(d["status"]["state"], "Holding", "{d}");
        assert_eq!(d["plan_id"], plan_id, "{d}");
        let measured = d["status"]["measured_length_m"].as_f64().unwrap();
        assert!(
            (measured - length).abs() <= tolerance,
            "{}: {measured} m, plan.json says {length} m",
            d["device"]
        );
    }
    drop(sim);
}
