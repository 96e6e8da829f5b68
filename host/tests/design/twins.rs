//! Symmetric twins in the orientation search: the sampling loop skips a start
//! its search calls the image of an earlier one, and `formwork plan` does so on
//! a symmetric model, where every skipped start is a mirror image of a run's.

use crate::support::export::plan_small;
use formwork::design::race::Lane;
use formwork::design::sampling::{sample, LocalRun, LocalSearch, SamplingParams};
use formwork::design::stability_map::{MapParams, StabilityMap};
use formwork::mesh::primitives::{cuboid_subdivided, icosphere};
use formwork::mesh::write::{encode, Encoding};
use nalgebra::{Matrix3, Vector3};

/// The mirror across the plane x = 0, acting on directions.
fn mirror_x() -> Matrix3<f64> {
    Matrix3::from_diagonal(&Vector3::new(-1.0, 1.0, 1.0))
}

/// A search on a model symmetric across x = 0: a start within 0.1 rad of an
/// earlier one's mirror image is its twin. Its objective is the start's z.
struct Mirrored;

impl LocalSearch for Mirrored {
    type Outcome = ();
    fn run(&self, start: &Vector3<f64>, _lane: &Lane<'_>) -> LocalRun<()> {
        LocalRun {
            visited: vec![*start],
            objective: start.z,
            outcome: (),
        }
    }

    fn twin(&self, a: &Vector3<f64>, b: &Vector3<f64>) -> Option<Matrix3<f64>> {
        ((mirror_x() * a).angle(b) < 0.1).then(mirror_x)
    }
}

/// With twins skipped, no run starts at the mirror image of another, every
/// skipped start is the image of the run it names, and the runs still number
/// `max_runs`; with them run, the loop is the paper's, and on this box's map it
/// runs a mirror pair.
#[test]
fn the_sampling_loop_skips_mirror_images_and_fills_the_batch_with_distinct_starts() {
    let map = StabilityMap::compute(
        &cuboid_subdivided(Vector3::new(0.4, 0.25, 0.15), 6),
        &MapParams {
            samples: 3000,
            ..MapParams::default()
        },
    )
    .unwrap();
    let params = SamplingParams {
        batch: 2,
        max_runs: 4,
        tau: 0.0,
        ..SamplingParams::default()
    };
    let dir = |i: usize| map.samples()[i].direction;
    let mirrored_pair = |starts: &[usize]| {
        starts.iter().any(|&a| {
            starts
                .iter()
                .any(|&b| a != b && (mirror_x() * dir(a)).angle(&dir(b)) < 0.1)
        })
    };
    let skipped = sample(&map, &Mirrored, &params);
    let starts: Vec<usize> = skipped.runs.iter().map(|c| c.start_index).collect();
    assert_eq!(starts.len(), 4);
    assert!(!mirrored_pair(&starts), "a run at a twin: {starts:?}");
    assert!(
        !skipped.twins.is_empty(),
        "the box's peaks come in mirror pairs"
    );
    for t in &skipped.twins {
        let of = skipped
            .runs
            .iter()
            .find(|c| c.order == t.of)
            .expect("a twin names a run");
        assert_eq!(of.start_index, t.of_start_index);
        assert!((mirror_x() * dir(of.start_index)).angle(&dir(t.start_index)) < 0.1);
        assert!(!starts.contains(&t.start_index));
    }
    let paper = SamplingParams {
        skip_twins: false,
        ..params
    };
    let all = sample(&map, &Mirrored, &paper);
    assert!(all.twins.is_empty());
    let starts: Vec<usize> = all.runs.iter().map(|c| c.start_index).collect();
    assert!(
        mirrored_pair(&starts),
        "without the skip the loop runs a mirror pair: {starts:?}"
    );
}

/// A search on a model every map of which is a symmetry (a sphere, say):
/// every start is a twin of the first.
struct Round;

impl LocalSearch for Round {
    type Outcome = ();
    fn run(&self, start: &Vector3<f64>, lane: &Lane<'_>) -> LocalRun<()> {
        Mirrored.run(start, lane)
    }

    fn twin(&self, _a: &Vector3<f64>, _b: &Vector3<f64>) -> Option<Matrix3<f64>> {
        Some(Matrix3::identity())
    }
}

/// When every start is a twin there is no distinct start to run instead, so
/// the twins run and the loop is the paper's, ending as it does.
#[test]
fn when_every_start_is_a_twin_the_twins_run() {
    let map = StabilityMap::compute(
        &icosphere(0.2, 3),
        &MapParams {
            samples: 2000,
            ..MapParams::default()
        },
    )
    .unwrap();
    let params = SamplingParams {
        batch: 2,
        max_runs: 3,
        tau: 0.0,
        ..SamplingParams::default()
    };
    let skipped = sample(&map, &Round, &params);
    let paper = sample(
        &map,
        &Round,
        &SamplingParams {
            skip_twins: false,
            ..params
        },
    );
    assert!(skipped.twins.is_empty());
    let key = |s: &formwork::design::sampling::Sampled<()>| {
        s.runs.iter().map(|c| c.start_index).collect::<Vec<_>>()
    };
    assert_eq!(key(&skipped), key(&paper));
    assert_eq!(skipped.runs.len(), 3);
}

/// [`plan_small`] with two starts and no rescue starts, plus `extra`; its
/// report.
fn plan(model: &std::path::Path, out: &std::path::Path, extra: &[&str]) -> serde_json::Value {
    let flags = ["--starts", "2", "--rescue-starts", "0"];
    let o = plan_small(model, out, &[&flags[..], extra].concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn unit(v: &serde_json::Value) -> Vector3<f64> {
    let c: Vec<f64> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    Vector3::new(c[0], c[1], c[2])
}

/// Whether some sign flip of the axes (the symmetries of an axis-aligned
/// ellipsoid) carries `a` to within 0.1 rad of `b`, other than none.
fn flipped(a: &Vector3<f64>, b: &Vector3<f64>) -> bool {
    (1..8).any(|k: u8| {
        let s = |bit: u8| if k & bit != 0 { -1.0 } else { 1.0 };
        Vector3::new(s(1) * a.x, s(2) * a.y, s(4) * a.z).angle(b) < 0.1
    })
}

/// On an axis-aligned ellipsoid of 0.4 × 0.3 × 0.2 m (symmetric across all
/// three coordinate planes) plan skips the mirror image of its first start
/// (hung from one flat side or the other) and runs a distinct orientation,
/// reporting the twin; `--run-twins` runs the pair, as the paper's loop does.
#[test]
fn plan_skips_the_twins_of_a_symmetric_model_and_reports_them() {
    let tmp = tempfile::tempdir().unwrap();
    let mut mesh = icosphere(0.1, 2);
    for p in &mut mesh.positions {
        p.x *= 2.0;
        p.y *= 1.5;
    }
    let model = tmp.path().join("ellipsoid.obj");
    std::fs::write(&model, encode(&mesh, Encoding::Obj)).unwrap();
    let v = plan(&model, &tmp.path().join("skip"), &[]);
    let runs = v["runs"].as_array().unwrap();
    let twins = v["twins"].as_array().unwrap();
    assert_eq!(runs.len(), 2);
    assert!(!twins.is_empty(), "{v}");
    let (a, b) = (unit(&runs[0]["start"]), unit(&runs[1]["start"]));
    assert!(!flipped(&a, &b), "the runs are twins: {a} {b}");
    for t in twins {
        let (start, of) = (unit(&t["start"]), unit(&t["twin_of"]));
        assert!(flipped(&of, &start), "{t}");
        assert!(of == a || of == b, "a twin names a run's start: {t}");
    }
    let all = plan(&model, &tmp.path().join("all"), &["--run-twins"]);
    assert!(all["twins"].as_array().unwrap().is_empty());
    let runs = all["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2);
    assert!(
        flipped(&unit(&runs[0]["start"]), &unit(&runs[1]["start"])),
        "the paper's loop runs a twin pair here: {}",
        all["runs"]
    );
}
