//! Orientation search on real models: the stability map, its peaks, the compactness
//! filter and the sampling loop; and `formwork orient` through the real binary.

use formwork::design::race::{Lane, RaceParams};
use formwork::design::sampling::{
    sample_orientations, LocalRun, LocalSearch, MapBasin, SamplingParams,
};
use formwork::design::stability_map::{MapParams, StabilityMap};
use formwork::mesh::default_model::bean;
use formwork::mesh::intake::{self, LoadOptions, Units};
use formwork::mesh::TriMesh;
use nalgebra::Vector3;
use std::process::Command;
use std::sync::Mutex;

use crate::support::meshes::meshes;

fn load(name: &str, units: Units) -> Option<TriMesh> {
    let path = meshes()?.join(name);
    let opts = LoadOptions {
        units,
        ..LoadOptions::default()
    };
    Some(intake::load(&path, &opts).expect("test mesh loads").mesh)
}

/// The S letter hangs best from one of its sides (paper Fig. 6: "left-side up"), and
/// its face-on orientations — an S-shaped frame — are removed by the filter.
#[test]
fn letter_s_hangs_from_its_side_and_not_face_on() {
    let Some(mesh) = load("S_round.stl", Units::Mm) else {
        return;
    };
    let map = StabilityMap::compute(&mesh, &MapParams::default()).unwrap();
    assert!(map.stable());
    let peaks = map.peaks();
    let best = map.samples()[peaks[0]].direction;
    assert!(
        best.x.abs() > 0.99,
        "best orientation {best} is not a side of the S"
    );
    let face_on = map.sphere().nearest(&Vector3::z());
    let s = &map.samples()[face_on];
    assert!(
        s.filtered,
        "face-on S not filtered: compactness {}",
        s.stability.compactness
    );
    assert!(
        s.stability.phi > map.samples()[peaks[0]].stability.phi,
        "face-on is the raw maximum"
    );
    for w in peaks.windows(2) {
        assert!(map.samples()[w[0]].phi_hat >= map.samples()[w[1]].phi_hat);
    }
}

/// Φ̂ is normalized to [0, 1], its maximum is 1, and the map does not depend on the
/// model's size or position (ε is relative to the diagonal).
#[test]
fn map_is_normalized_and_scale_free() {
    let params = MapParams {
        samples: 2000,
        ..MapParams::default()
    };
    let small = bean();
    let mut large = small.clone();
    large.scale(10.0);
    large.translate(&Vector3::new(3.0, -4.0, 12.0));
    let a = StabilityMap::compute(&small, &params).unwrap();
    let b = StabilityMap::compute(&large, &params).unwrap();
    let max = a.phi_hat().into_iter().fold(0.0, f64::max);
    assert_eq!(max, 1.0);
    assert!(a.phi_hat().iter().all(|v| (0.0..=1.0).contains(v)));
    for (s, t) in a.samples().iter().zip(b.samples()) {
        assert!((s.stability.phi - t.stability.phi).abs() < 1e-9);
        assert_eq!(s.stability.suspended, t.stability.suspended);
    }
    assert_eq!(a.peaks(), b.peaks());
}

/// The bean's stability map on 3000 samples.
fn bean_map() -> StabilityMap {
    StabilityMap::compute(
        &bean(),
        &MapParams {
            samples: 3000,
            ..MapParams::default()
        },
    )
    .unwrap()
}

/// A local search that only records where it was started and reports a path of
/// three orientations around the start.
struct Recorder(Mutex<Vec<Vector3<f64>>>);

impl LocalSearch for Recorder {
    type Outcome = ();
    fn run(&self, start: &Vector3<f64>, _lane: &Lane<'_>) -> LocalRun<()> {
        self.0.lock().unwrap().push(*start);
        let side = start.cross(&Vector3::new(0.3, 0.5, 0.8)).normalize();
        LocalRun {
            visited: vec![
                *start,
                (start + side * 0.05).normalize(),
                (start - side * 0.05).normalize(),
            ],
            objective: start.z,
            outcome: (),
        }
    }
}

/// The loop starts at the map's peak, only starts where the damped prior is ≥ τ,
/// stops below τ, ranks by objective and is deterministic.
#[test]
fn sampling_loop_follows_the_prior() {
    let map = bean_map();
    let params = SamplingParams {
        batch: 1,
        ..SamplingParams::default()
    };
    let rec = Recorder(Mutex::new(Vec::new()));
    let runs = sample_orientations(&map, &rec, &params);
    let starts = rec.0.lock().unwrap().clone();
    assert!(!runs.is_empty() && runs.len() <= params.max_runs);
    assert_eq!(starts[0], map.samples()[map.peaks()[0]].direction);
    assert!(runs.iter().all(|c| c.prior >= params.tau));
    for w in runs.windows(2) {
        assert!(w[0].run.objective <= w[1].run.objective);
    }
    let again = sample_orientations(&map, &Recorder(Mutex::new(Vec::new())), &params);
    let key = |r: &[formwork::design::sampling::Candidate<()>]| {
        r.iter().map(|c| c.start_index).collect::<Vec<_>>()
    };
    assert_eq!(key(&runs), key(&again));
    // Batched runs (2 at a time) obey the same rules.
    let batched = sample_orientations(
        &map,
        &MapBasin::new(&map),
        &SamplingParams { batch: 2, ..params },
    );
    assert!(batched.iter().all(|c| c.prior >= params.tau));
    assert_eq!(batched[0].start_index, map.peaks()[0]);
}

/// A local search whose first `bad` runs end unacceptably (near a
/// snap-through, say) and whose later ones do not; the outcome is the run's
/// order.
struct Picky {
    bad: usize,
    runs: Mutex<usize>,
}

impl LocalSearch for Picky {
    type Outcome = usize;
    fn run(&self, start: &Vector3<f64>, _lane: &Lane<'_>) -> LocalRun<usize> {
        let mut n = self.runs.lock().unwrap();
        *n += 1;
        LocalRun {
            visited: vec![*start],
            objective: start.z,
            outcome: *n,
        }
    }

    fn acceptable(&self, outcome: &usize) -> bool {
        *outcome > self.bad
    }
}

/// Rescue runs: while no run is acceptable the loop goes past `max_runs`, by at
/// most `rescue_runs`, and stops as soon as one is; with every run acceptable
/// it stops at `max_runs` as before.
#[test]
fn sampling_loop_runs_rescue_starts_only_while_no_run_is_acceptable() {
    let map = bean_map();
    let params = SamplingParams {
        batch: 1,
        max_runs: 2,
        rescue_runs: 3,
        tau: 0.0,
        ..SamplingParams::default()
    };
    let count = |bad: usize, params: &SamplingParams| {
        let picky = Picky {
            bad,
            runs: Mutex::new(0),
        };
        let runs = sample_orientations(&map, &picky, params);
        let acceptable = runs
            .iter()
            .filter(|c| picky.acceptable(&c.run.outcome))
            .count();
        (runs.len(), acceptable)
    };
    assert_eq!(count(0, &params), (2, 2), "all acceptable: max_runs");
    assert_eq!(count(1, &params), (2, 1), "the second run is acceptable");
    assert_eq!(count(2, &params), (3, 1), "one rescue run, which passes");
    assert_eq!(count(4, &params), (5, 1), "the last rescue run passes");
    assert_eq!(count(9, &params), (5, 0), "rescue exhausted");
    let none = SamplingParams {
        rescue_runs: 0,
        ..params.clone()
    };
    assert_eq!(count(9, &none), (2, 0), "no rescue runs");
    // Batches of two: the rescue batch may finish both its runs.
    let batched = SamplingParams { batch: 2, ..params };
    assert_eq!(count(2, &batched), (4, 2));
}

/// A local search whose objective at the race's checkpoint is `2 + z` of its
/// start (z the up component, so the starts differ), ten times that for a
/// start below the equator, and which halves it if it goes on; the outcome says
/// whether the race stopped it.
struct Racer;

impl LocalSearch for Racer {
    type Outcome = bool;
    fn run(&self, start: &Vector3<f64>, lane: &Lane<'_>) -> LocalRun<bool> {
        let at_checkpoint = (2.0 + start.z) * if start.z < 0.0 { 10.0 } else { 1.0 };
        let outpaced = lane.checkpoint().is_some() && lane.outpaced(at_checkpoint);
        LocalRun {
            visited: vec![*start],
            objective: if outpaced {
                at_checkpoint
            } else {
                0.5 * at_checkpoint
            },
            outcome: outpaced,
        }
    }
}

/// The race: a start far behind the best of its batch (or of an earlier
/// batch) at the checkpoint stops there, one close to it does not, and the
/// verdicts are the same whatever order the threads run in.
#[test]
fn sampling_loop_stops_starts_far_behind_in_the_race() {
    let map = bean_map();
    let params = SamplingParams {
        batch: 2,
        max_runs: 6,
        tau: 0.0,
        race: RaceParams {
            after: 2,
            ratio: 3.0,
        },
        ..SamplingParams::default()
    };
    let verdicts = |params: &SamplingParams| {
        let mut v: Vec<(usize, usize, bool)> = sample_orientations(&map, &Racer, params)
            .iter()
            .map(|c| (c.order, c.start_index, c.run.outcome))
            .collect();
        v.sort();
        v
    };
    let raced = verdicts(&params);
    let at = |i: usize| {
        let z = map.samples()[i].direction.z;
        (2.0 + z) * if z < 0.0 { 10.0 } else { 1.0 }
    };
    // Run k is in batch k / 2 and races its batch and every earlier run.
    for &(k, i, outpaced) in &raced {
        let best = (raced.iter())
            .filter(|r| r.0 / 2 <= k / 2)
            .map(|r| at(r.1))
            .fold(f64::INFINITY, f64::min);
        assert_eq!(outpaced, at(i) > 3.0 * best, "run {k}");
    }
    assert!(raced.iter().any(|r| r.2) && raced.iter().any(|r| !r.2));
    for _ in 0..5 {
        assert_eq!(verdicts(&params), raced, "deterministic");
    }
    let off = verdicts(&SamplingParams {
        race: RaceParams::default(),
        ..params
    });
    let starts = |v: &[(usize, usize, bool)]| v.iter().map(|r| r.1).collect::<Vec<_>>();
    assert_eq!(starts(&off), starts(&raced));
    assert!(off.iter().all(|r| !r.2), "no race, no stop");
}

fn formwork(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_formwork"))
        .args(args)
        .env_remove("RUST_LOG")
        .output()
        .expect("run formwork")
}

/// `formwork orient --json` prints one JSON object with the peaks and writes the PNG.
#[test]
fn orient_command_reports_peaks_and_writes_the_map() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("maps");
    let o = formwork(&[
        "orient",
        "--json",
        "--samples",
        "3000",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("one JSON object");
    let peaks = v["peaks"].as_array().unwrap();
    assert!(!peaks.is_empty());
    for p in peaks {
        let d: Vec<f64> = p["direction"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        assert!((d.iter().map(|x| x * x).sum::<f64>() - 1.0).abs() < 1e-9);
        let (t, f) = (
            p["polar_rad"].as_f64().unwrap(),
            p["azimuth_rad"].as_f64().unwrap(),
        );
        assert!((t.sin() * f.cos() - d[0]).abs() < 1e-9 && (t.cos() - d[2]).abs() < 1e-9);
    }
    assert_eq!(peaks[0]["phi_hat"].as_f64(), Some(1.0));
    assert!(!v["candidates"].as_array().unwrap().is_empty());
    let png = std::fs::read(out.join("stability_map.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
}

/// Bad input: an open mesh is refused with exit 3 naming the file; a bad option is a
/// usage error (exit 2); nothing is printed on stdout.
#[test]
fn orient_command_refuses_bad_input() {
    let o = formwork(&["orient", "--epsilon", "2"]);
    assert_eq!(o.status.code(), Some(2));
    let Some(dir) = meshes() else { return };
    let path = dir.join("mushroom.off");
    let tmp = tempfile::tempdir().unwrap();
    let o = formwork(&[
        "orient",
        path.to_str().unwrap(),
        "--out",
        tmp.path().to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(
        err.starts_with("formwork: ") && err.contains("mushroom.off"),
        "{err}"
    );
    assert!(o.stdout.is_empty());
    assert!(!tmp.path().join("stability_map.png").exists());
}
