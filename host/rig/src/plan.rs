//! The rig plan (`plan.json`): everything the workshop sets up and the rig executes
//! for one cast — one set of types shared by export (which writes it), the rig client
//! (which validates and applies it), `hil_sim` (whose loads follow it) and the tests.
//!
//! Units: every length is metres, every force newtons, mass kilograms, volume m³,
//! density kg/m³ (field names carry the unit as a suffix). Positions are in the **rig
//! frame**: the design frame rotated so that z is the hanging direction `d` (up,
//! opposite gravity during the cast) and translated so that z = 0 is the suspension
//! height (the frame plane).
//!
//! Integrity: `checksum` is `fnv1a64:<16 hex digits>`, the 64-bit FNV-1a hash of the
//! canonical serialization of the content — compact `serde_json` of the plan with
//! `checksum` set to the empty string. Floats are written shortest-round-trip and read
//! back exactly (`serde_json`'s `float_roundtrip`), so formatting changes (indentation,
//! `1.0` vs `1`) keep the checksum while any change of a value breaks it.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

/// The schema version this build reads and writes (2: a fill level's expected
/// tension may be `null`, not computed; 3: the fill carries the pour rate the plan
/// assumes, `fill.pour_rate_m3_s`, which the pour monitor tracks the fill with).
pub const PLAN_SCHEMA_VERSION: u32 = 3;

/// The fill fractions (of the full fill volume) at which each string's expected
/// tension is given in [`StringSupport::tension_by_fill_n`]: 10 %, 20 %, …, 100 %.
pub const FILL_FRACTIONS: [f64; 10] = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0];

/// One cast's rig plan. Build it with all fields, then [`RigPlan::seal`] it (or save
/// it with [`RigPlan::save`], which seals a copy).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigPlan {
    /// Must equal [`PLAN_SCHEMA_VERSION`].
    pub schema_version: u32,
    /// `fnv1a64:<hex>` over the content (see the module docs); empty before sealing.
    pub checksum: String,
    /// What is being cast.
    pub model: ModelInfo,
    /// The unit system of every number in the plan.
    pub units: PlanUnits,
    /// Where the rig frame sits in the design frame.
    pub frame: RigFrame,
    /// The fixed suspension of the fabric rim.
    pub suspension: Suspension,
    /// The pour.
    pub fill: Fill,
    /// String supports, each set by one winch.
    pub strings: Vec<StringSupport>,
    /// Plane supports, each positioned by one actuator.
    pub planes: Vec<PlaneSupport>,
    /// Cables sewn along loops on the panels (passive, not driven by the rig).
    pub cables: Vec<CableSupport>,
}

/// The unit system of a plan. Only SI exists; the field makes the choice explicit in
/// the file so that a reader never guesses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum PlanUnits {
    /// Metres, newtons, kilograms, seconds (m³ for volumes, kg/m³ for density).
    #[serde(rename = "m-N-kg-s")]
    Si,
}

/// The model the plan was computed for.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelInfo {
    /// Model name (usually the target mesh's file stem).
    pub name: String,
    /// The unit the target mesh was given in (e.g. `"mm"`); informational, the plan
    /// itself is SI.
    pub source_units: String,
}

/// The rig frame in design coordinates: origin, x axis and z axis (= `d`); y = z × x.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigFrame {
    /// The hanging direction `d` (unit vector, design frame): up during the cast.
    pub d: [f64; 3],
    /// The rig frame's x axis in the design frame (unit, orthogonal to `d`).
    pub x_axis: [f64; 3],
    /// The rig origin in design coordinates, m: a point at the suspension height.
    pub origin_design_m: [f64; 3],
    /// z of the frame base (the floor the posts and actuators stand on) in the rig
    /// frame, m; negative, since the base is below the suspension.
    pub base_z_m: f64,
}

/// The fixed suspension of the fabric rim.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Suspension {
    /// Suspension points on the rim, rig frame, m (z ≈ 0).
    pub points_m: Vec<[f64; 3]>,
    /// The suspension polygon seen from above: (x, y) in the rig frame, m,
    /// counter-clockwise, at least three corners.
    pub polygon_m: Vec<[f64; 2]>,
}

/// The pour.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fill {
    /// Height of the plaster surface at full fill, rig-frame z, m.
    pub level_m: f64,
    /// Plaster volume at full fill, m³.
    pub volume_m3: f64,
    /// Plaster density, kg/m³.
    pub density_kg_m3: f64,
    /// Plaster mass at full fill, kg (= density · volume).
    pub mass_kg: f64,
    /// The pour rate the plan assumes, m³/s (positive): the pour monitor's prior on
    /// how fast the fill rises (`pour_rate_m3_s / volume_m3` of the volume per
    /// second) and the rate its "ahead of the plan" alarm is measured against.
    pub pour_rate_m3_s: f64,
    /// Height of the liquid surface above the top of the suspension, m (≥ 0): the
    /// funnel or standpipe the crew builds so that the whole surface is under
    /// pressure; `level_m` includes it. 0 (the default when absent) fills to the
    /// top of the suspension.
    #[serde(default)]
    pub fill_head_m: f64,
}

impl Fill {
    /// The fill fraction the planned pour adds per second, 1/s
    /// (`pour_rate_m3_s / volume_m3`; `None` for an empty fill volume).
    pub fn planned_fill_rate_per_s(&self) -> Option<f64> {
        (self.volume_m3 > 0.0).then(|| self.pour_rate_m3_s / self.volume_m3)
    }
}

/// A point on the fabric: where to sew it (panel coordinates) and where it ends up
/// (rig frame, predicted at full fill).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Attachment {
    /// Panel id (index into the design's panels).
    pub panel: usize,
    /// Position on the flat panel, m; x = warp, y = weft.
    pub panel_point_m: [f64; 2],
    /// Predicted position at full fill, rig frame, m.
    pub point_m: [f64; 3],
}

/// A string from a frame anchor (a winch) to a point on the fabric.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StringSupport {
    /// Unique string id, e.g. `"S1"`.
    pub id: String,
    /// Frame anchor (where the cord leaves the winch), rig frame, m.
    pub anchor_m: [f64; 3],
    /// Where the string is sewn on.
    pub attachment: Attachment,
    /// Unloaded (rest) length of the cord between anchor and attachment, m: the
    /// length the winch pays out.
    pub unloaded_length_m: f64,
    /// Expected tension at full fill, N.
    pub tension_full_n: f64,
    /// Expected tension at the fill fractions [`FILL_FRACTIONS`], N; `None`
    /// (`null` in the file) at a level whose partial-fill solve did not converge:
    /// not computed. The last (100 %) is always given.
    pub tension_by_fill_n: [Option<f64>; 10],
}

impl StringSupport {
    /// The tabulated points (fill fraction, tension N) that were computed,
    /// starting with (0, 0): an empty bag's weight is neglected.
    fn known_points(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        std::iter::once((0.0, 0.0)).chain(
            FILL_FRACTIONS
                .iter()
                .zip(&self.tension_by_fill_n)
                .filter_map(|(&x, t)| t.map(|t| (x, t))),
        )
    }

    /// Expected tension at fill fraction `fill` ∈ [0, 1], N: piecewise linear through
    /// (0, 0) and the ten tabulated points; clamped outside [0, 1]. `None` between
    /// two levels when either was not computed: no expectation to hold a measured
    /// tension against there.
    pub fn expected_tension_n(&self, fill: f64) -> Option<f64> {
        let f = fill.clamp(0.0, 1.0);
        let mut prev = (0.0, Some(0.0));
        for (&x, &t) in FILL_FRACTIONS.iter().zip(&self.tension_by_fill_n) {
            if f <= x {
                return lerp(prev, (x, t), f);
            }
            prev = (x, t);
        }
        prev.1
    }

    /// Tension at fill fraction `fill` ∈ [0, 1], N, piecewise linear through (0, 0)
    /// and the computed levels only: bridges a level that was not computed (for
    /// estimating the fill from all strings together and for simulating a load,
    /// where a curve is needed everywhere); clamped outside [0, 1].
    pub fn bridged_tension_n(&self, fill: f64) -> f64 {
        let f = fill.clamp(0.0, 1.0);
        let mut prev = (0.0, 0.0);
        for (x, t) in self.known_points() {
            if f <= x && x > prev.0 {
                return prev.1 + (t - prev.1) * (f - prev.0) / (x - prev.0);
            }
            prev = (x, t);
        }
        prev.1
    }
}

/// The linear interpolation at `f` between two tabulated points, `None` when either
/// tension is missing (except at the other, computed point itself).
fn lerp(a: (f64, Option<f64>), b: (f64, Option<f64>), f: f64) -> Option<f64> {
    if f == b.0 {
        return b.1;
    }
    if f == a.0 {
        return a.1;
    }
    let (ta, tb) = (a.1?, b.1?);
    Some(ta + (tb - ta) * (f - a.0) / (b.0 - a.0))
}

/// A rigid plane the fabric rests on, set to height by an actuator.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlaneSupport {
    /// Unique plane id, e.g. `"P1"`.
    pub id: String,
    /// A point on the plane, rig frame, m.
    pub origin_m: [f64; 3],
    /// Unit normal, pointing to the side the fabric is on.
    pub normal: [f64; 3],
    /// Unit in-plane axis u; v = normal × u.
    pub u_axis: [f64; 3],
    /// The plate's outline in (u, v) plane coordinates about `origin_m`, m, at least
    /// three corners.
    pub extent_m: Vec<[f64; 2]>,
    /// Height of `origin_m` above the frame base, m: the actuator's set length.
    pub height_above_base_m: f64,
    /// Expected normal load on the plane at full fill, N.
    pub load_full_n: f64,
}

/// A cable sewn along a closed loop on the panels.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CableSupport {
    /// Unique cable id, e.g. `"C1"`.
    pub id: String,
    /// The loop's points in order (closed: the last joins the first).
    pub loop_points: Vec<Attachment>,
    /// Rest length of the cable, m.
    pub rest_length_m: f64,
    /// Expected tension at full fill, N.
    pub tension_full_n: f64,
}

/// One thing wrong with a plan's content, named by its JSON path.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanIssue {
    /// JSON path of the offending field, e.g. `strings[2].unloaded_length_m`.
    pub field: String,
    /// What is wrong with it.
    pub problem: String,
}

impl std::fmt::Display for PlanIssue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.field, self.problem)
    }
}

/// Why a plan was refused.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    /// Reading or writing the file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The error happened in this file.
    #[error("{}: {source}", path.display())]
    InFile {
        /// The plan file.
        path: PathBuf,
        /// What was wrong with it.
        source: Box<PlanError>,
    },
    /// Not JSON, or not shaped like a plan (serde's message names line and column).
    #[error("not a valid rig plan: {0}")]
    Syntax(#[from] serde_json::Error),
    /// A schema version this build does not read (an older one: write the plan again
    /// with this formwork).
    #[error(
        "unsupported plan schema version {found} (this formwork reads version {supported}{})",
        older_hint(.found, .supported)
    )]
    UnknownVersion {
        /// The version in the file.
        found: u64,
        /// [`PLAN_SCHEMA_VERSION`].
        supported: u32,
    },
    /// The stored checksum does not match the content.
    #[error("checksum mismatch: the file says {stored:?} but its content hashes to {computed:?} (edited or corrupted)")]
    Checksum {
        /// The checksum in the file.
        stored: String,
        /// The checksum of the content.
        computed: String,
    },
    /// The content is well-formed but wrong; every issue found is listed.
    #[error("invalid plan: {}", join_issues(.0))]
    Invalid(Vec<PlanIssue>),
}

/// What to do about a plan older than this build reads.
fn older_hint(found: &u64, supported: &u32) -> &'static str {
    if *found < u64::from(*supported) {
        "; write the plan again with `formwork plan`"
    } else {
        ""
    }
}

fn join_issues(issues: &[PlanIssue]) -> String {
    issues
        .iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join("; ")
}

impl RigPlan {
    /// The string with this id.
    pub fn string(&self, id: &str) -> Option<&StringSupport> {
        self.strings.iter().find(|s| s.id == id)
    }

    /// The plane with this id.
    pub fn plane(&self, id: &str) -> Option<&PlaneSupport> {
        self.planes.iter().find(|p| p.id == id)
    }
}

mod check;
mod file;

#[cfg(test)]
mod tests;
