//! The rig plan of a design at equilibrium: frame, suspension, fill, supports,
//! and each string's expected tension at ten fill levels for monitoring the pour.
//!
//! Rig frame: z = d (up), origin at the centroid of the suspension vertices
//! (at the suspension height), x = the design x axis projected off d (design y
//! when x is parallel to d), y = z × x. A point p maps to
//! ((p−o)·x, (p−o)·y, (p−o)·d).
//!
//! Partial fill, for the expected tensions: [`tension_by_fill`].

mod tension;

pub use tension::{fill_levels, tension_by_fill, FillLevel};

use super::fill::volume_below;
use super::from_design::locate;
use formwork_design::hull2d::convex_hull;
use formwork_design::model::Design;
use formwork_physics::solve::{NewtonParams, SolveError, Solver};
use formwork_physics::{Load, Model};
use formwork_rig::plan::{
    Attachment, CableSupport, Fill, ModelInfo, PlanIssue, PlanUnits, PlaneSupport, RigFrame,
    RigPlan, StringSupport, Suspension, PLAN_SCHEMA_VERSION,
};
use nalgebra::{Point2, Point3, Vector3};

/// Plan tunables.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanParams {
    /// Frame base below the lowest point of the filled shape, m (default 0.1).
    pub base_clearance_m: f64,
    /// A vertex within this distance of a plane counts as resting on it, m
    /// (default 0.002).
    pub contact_distance_m: f64,
    /// Margin added around a plane's contact region, m (default 0.02).
    pub plane_margin_m: f64,
    /// Relative volume error accepted at a partial fill level, as a fraction of the
    /// full volume (default 0.002). A level off by δ·V reports the tension of fill
    /// f + δ instead of f, off by (dT/df)·δ; near empty, where T itself is small
    /// and dT/df is largest relative to it, 0.2 % keeps that within about 1 % of
    /// the tension, and the secant search of [`tension_by_fill`] gets there in one
    /// or two solves per level.
    pub volume_tolerance: f64,
    /// Secant corrections of a partial fill level (default 4).
    pub max_level_corrections: usize,
    /// Steps of the viscous relaxation where Newton stalls at a partial fill
    /// level (default 2000).
    pub relax_iterations: usize,
    /// Relative force residual a partial fill level is held to, unless the
    /// full level's Newton tolerance is looser (default 1e-3). A level's only
    /// product is each string's tension, which the rig monitor compares within
    /// [`ALARM_FRACTION`](formwork_rig::monitor::ALARM_FRACTION) of it (at least
    /// [`ALARM_FLOOR_N`](formwork_rig::monitor::ALARM_FLOOR_N)). Below a full fill
    /// the residual left is the wrinkled fabric above the liquid, held by
    /// tension along one direction only and with no stiffness across it, whose
    /// last decades Newton and the relaxation reach slowest while the tensions
    /// they would change move by a small fraction of that band: 1e-3 keeps
    /// every tension within a fiftieth of it (`docs/benchmarks.md`, "The rig
    /// plan's tension table").
    pub level_tolerance: f64,
    /// The pour rate the plan assumes, m³/s (default [`DEFAULT_POUR_RATE_M3_S`]):
    /// written as `fill.pour_rate_m3_s`, the pour monitor's prior on how fast the
    /// fill rises.
    pub pour_rate_m3_s: f64,
}

/// The pour rate a plan assumes unless told, m³/s: 10 L/min, plaster poured by
/// hand from buckets.
pub const DEFAULT_POUR_RATE_M3_S: f64 = 10e-3 / 60.0;

impl Default for PlanParams {
    fn default() -> Self {
        Self {
            base_clearance_m: 0.1,
            contact_distance_m: 0.002,
            plane_margin_m: 0.02,
            volume_tolerance: 0.002,
            max_level_corrections: 4,
            relax_iterations: 2000,
            level_tolerance: 1e-3,
            pour_rate_m3_s: DEFAULT_POUR_RATE_M3_S,
        }
    }
}

/// Why a plan could not be built.
#[derive(Debug, thiserror::Error)]
pub enum PlanBuildError {
    /// The model's load is not a hydrostatic fill.
    #[error("the model has no hydrostatic fill")]
    NotHydrostatic,
    /// Fewer than three non-collinear suspension vertices.
    #[error("the suspension needs at least three non-collinear held vertices ({0} held)")]
    Suspension(usize),
    /// A partial-fill solve failed to run.
    #[error("forward solve at {percent:.0} % fill: {source}")]
    Solve {
        /// Fill percentage.
        percent: f64,
        /// The cause.
        source: SolveError,
    },
    /// A support vertex is in no panel.
    #[error("{what}: sewn vertex {vertex} is in no panel")]
    Unattached {
        /// The support.
        what: String,
        /// The vertex.
        vertex: usize,
    },
    /// The plan failed its own checks.
    #[error("invalid plan: {}", .0.iter().map(ToString::to_string).collect::<Vec<_>>().join("; "))]
    Invalid(Vec<PlanIssue>),
}

/// What the plan is built from.
#[derive(Clone, Copy, Debug)]
pub struct PlanSource<'a> {
    /// Model name.
    pub name: &'a str,
    /// Unit the target mesh was given in (informational).
    pub source_units: &'a str,
    /// The design (panels, for sewing positions).
    pub design: &'a Design,
    /// The full-fill physics model (hydrostatic load, supports, held suspension),
    /// on the design's sewn mesh.
    pub model: &'a Model,
    /// Its equilibrium positions, m.
    pub full: &'a [Point3<f64>],
}

/// The rig frame: origin and axes (x, y, z = d) in design coordinates.
struct Frame {
    o: Vector3<f64>,
    x: Vector3<f64>,
    y: Vector3<f64>,
    z: Vector3<f64>,
}

impl Frame {
    fn rig(&self, p: &Point3<f64>) -> [f64; 3] {
        let q = p.coords - self.o;
        [q.dot(&self.x), q.dot(&self.y), q.dot(&self.z)]
    }
}

fn attachment(
    design: &Design,
    frame: &Frame,
    x: &[Point3<f64>],
    weights: &[(usize, f64)],
    what: &str,
) -> Result<Attachment, PlanBuildError> {
    let &(heaviest, _) = weights
        .iter()
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .ok_or_else(|| PlanBuildError::Unattached {
            what: what.into(),
            vertex: 0,
        })?;
    let (panel, _) = locate(design, heaviest).ok_or_else(|| PlanBuildError::Unattached {
        what: what.into(),
        vertex: heaviest,
    })?;
    let owner = &design.panels[panel];
    let (mut sum, mut wsum) = ([0.0, 0.0], 0.0);
    for &(v, w) in weights {
        if let Some(k) = owner.sewn_vertices.iter().position(|&s| s == v) {
            sum[0] += w * owner.vertices_2d[k][0];
            sum[1] += w * owner.vertices_2d[k][1];
            wsum += w;
        }
    }
    let p: Vector3<f64> = weights.iter().map(|&(v, w)| x[v].coords * w).sum();
    Ok(Attachment {
        panel,
        panel_point_m: [sum[0] / wsum, sum[1] / wsum],
        point_m: frame.rig(&Point3::from(p)),
    })
}

/// The rig frame's x axis for the hanging direction `z` (unit, design frame):
/// the design's x axis made orthogonal to `z`, or its y axis when `z` is along x.
pub(super) fn rig_x_axis(z: &Vector3<f64>) -> Vector3<f64> {
    [Vector3::x(), Vector3::y()]
        .into_iter()
        .map(|a| a - z * a.dot(z))
        .find(|a| a.norm() > 1e-6)
        .map_or_else(Vector3::x, |a| a.normalize())
}

/// Builds and checks the rig plan (unsealed: saving or `to_json` seals it).
pub fn build_plan(
    src: &PlanSource,
    solver: &mut Solver,
    newton: &NewtonParams,
    params: &PlanParams,
) -> Result<RigPlan, PlanBuildError> {
    let model = src.model;
    let x = src.full;
    let Load::Hydrostatic(hy) = model.load else {
        return Err(PlanBuildError::NotHydrostatic);
    };
    let held: Vec<usize> = (0..model.n_vertices).filter(|&v| model.fixed[v]).collect();
    if held.len() < 3 {
        return Err(PlanBuildError::Suspension(held.len()));
    }
    let z = hy.up.normalize();
    let centre: Vector3<f64> =
        held.iter().map(|&v| x[v].coords).sum::<Vector3<f64>>() / held.len() as f64;
    let x_axis = rig_x_axis(&z);
    let frame = Frame {
        o: centre,
        x: x_axis,
        y: z.cross(&x_axis),
        z,
    };
    let points_m: Vec<[f64; 3]> = held.iter().map(|&v| frame.rig(&x[v])).collect();
    let flat: Vec<Point2<f64>> = points_m.iter().map(|p| Point2::new(p[0], p[1])).collect();
    let hull = convex_hull(&flat);
    if hull.len() < 3 {
        return Err(PlanBuildError::Suspension(held.len()));
    }
    let lowest = x
        .iter()
        .map(|p| frame.rig(p)[2])
        .fold(f64::INFINITY, f64::min);
    let base_z_m = lowest.min(0.0) - params.base_clearance_m;
    let volume = volume_below(x, &model.faces, &z, hy.fill_level);
    let tensions = tension_by_fill(model, x, solver, newton, params)?;

    let mut strings = Vec::with_capacity(model.strings.len());
    for (k, s) in model.strings.iter().enumerate() {
        let id = format!("S{}", k + 1);
        strings.push(StringSupport {
            attachment: attachment(
                src.design,
                &frame,
                x,
                &s.attachment,
                &format!("string {id}"),
            )?,
            id,
            anchor_m: frame.rig(&Point3::from(s.anchor)),
            unloaded_length_m: s.rest_length_m,
            tension_full_n: s.tension(x),
            tension_by_fill_n: tensions[k],
        });
    }
    let mut planes = Vec::with_capacity(model.planes.len());
    for (k, pl) in model.planes.iter().enumerate() {
        let n = pl.normal.normalize();
        let u = [Vector3::x(), Vector3::y(), Vector3::z()]
            .into_iter()
            .map(|a| a - n * a.dot(&n))
            .max_by(|a, b| a.norm().total_cmp(&b.norm()))
            .map_or_else(Vector3::x, |a| a.normalize());
        let v_axis = n.cross(&u);
        // Only the plate's own region pushes, so only it sets the extent and load.
        let gaps: Vec<(usize, f64)> = (0..x.len())
            .filter(|&i| pl.touches(i))
            .map(|i| (i, (x[i].coords - pl.origin).dot(&n)))
            .collect();
        let load_full_n: f64 = gaps
            .iter()
            .map(|&(_, g)| pl.stiffness_n_per_m * (-g).max(0.0))
            .sum();
        let mut contact: Vec<Point2<f64>> = gaps
            .iter()
            .filter(|&&(_, g)| g <= params.contact_distance_m)
            .map(|&(i, _)| {
                let q = x[i].coords - pl.origin;
                Point2::new(q.dot(&u), q.dot(&v_axis))
            })
            .collect();
        if contact.is_empty() {
            contact.push(Point2::origin());
        }
        let (lo, hi) = contact.iter().fold(
            (
                Point2::new(f64::INFINITY, f64::INFINITY),
                Point2::new(f64::NEG_INFINITY, f64::NEG_INFINITY),
            ),
            |(lo, hi), p| {
                (
                    Point2::new(lo.x.min(p.x), lo.y.min(p.y)),
                    Point2::new(hi.x.max(p.x), hi.y.max(p.y)),
                )
            },
        );
        let m = params.plane_margin_m;
        let origin_rig = frame.rig(&Point3::from(pl.origin));
        planes.push(PlaneSupport {
            id: format!("L{}", k + 1),
            origin_m: origin_rig,
            normal: [n.dot(&frame.x), n.dot(&frame.y), n.dot(&frame.z)],
            u_axis: [u.dot(&frame.x), u.dot(&frame.y), u.dot(&frame.z)],
            extent_m: vec![
                [lo.x - m, lo.y - m],
                [hi.x + m, lo.y - m],
                [hi.x + m, hi.y + m],
                [lo.x - m, hi.y + m],
            ],
            height_above_base_m: origin_rig[2] - base_z_m,
            load_full_n,
        });
    }
    let mut cables = Vec::with_capacity(model.cables.len());
    for (k, c) in model.cables.iter().enumerate() {
        let id = format!("C{}", k + 1);
        let loop_points = c
            .vertices
            .iter()
            .map(|&v| attachment(src.design, &frame, x, &[(v, 1.0)], &format!("cable {id}")))
            .collect::<Result<Vec<_>, _>>()?;
        cables.push(CableSupport {
            id,
            loop_points,
            rest_length_m: c.rest_length_m,
            tension_full_n: c.tension(x),
        });
    }
    let plan = RigPlan {
        schema_version: PLAN_SCHEMA_VERSION,
        checksum: String::new(),
        model: ModelInfo {
            name: src.name.to_owned(),
            source_units: src.source_units.to_owned(),
        },
        units: PlanUnits::Si,
        frame: RigFrame {
            d: [z.x, z.y, z.z],
            x_axis: [frame.x.x, frame.x.y, frame.x.z],
            origin_design_m: [frame.o.x, frame.o.y, frame.o.z],
            base_z_m,
        },
        suspension: Suspension {
            points_m,
            polygon_m: hull.iter().map(|&i| [flat[i].x, flat[i].y]).collect(),
        },
        fill: Fill {
            level_m: hy.fill_level - frame.o.dot(&z),
            volume_m3: volume,
            density_kg_m3: hy.density,
            mass_kg: hy.density * volume,
            pour_rate_m3_s: params.pour_rate_m3_s,
            fill_head_m: (hy.fill_level
                - held
                    .iter()
                    .map(|&v| x[v].coords.dot(&z))
                    .fold(f64::NEG_INFINITY, f64::max))
            .max(0.0),
        },
        strings,
        planes,
        cables,
    };
    let issues = plan.check();
    if issues.is_empty() {
        Ok(plan)
    } else {
        Err(PlanBuildError::Invalid(issues))
    }
}
