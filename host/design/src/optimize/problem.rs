//! The inverse-design problem of one [`Design`]: its target, its design variables
//! and the physical model they define.
//!
//! Variables ([`Params`]): every panel vertex's 2-D coordinates X (m, x = warp, all
//! panels concatenated in panel order), the hanging orientation d (unit, up), the
//! unloaded length ℓ of every string and L⁰ of every cable (m), and the offset δ of
//! every plane along its normal (m; the plate's point is o + δn, o the design's).
//! A cord's stiffness EA/ℓ follows its length, EA fixed. The target is the design's sewn mesh as
//! given (vertex i of the deformed shape should land on it). For an orientation d the
//! suspension set Ψ is the band of target vertices within ε·D of the top along d
//! (D = bounding-box diagonal), held at their target positions, and the fill level
//! h₀ = max over Ψ of x̂·d is the top of that rim, raised by the fill head H
//! ([`Physical::fill_head_m`]) when the pour stands in a funnel or standpipe.

use nalgebra::{Point2, Unit, Vector2, Vector3};

use crate::model::Design;
use crate::objective::layout::PanelLayout;
use crate::objective::{self, Objective, ObjectiveError, Orientation, Weights};
use crate::opening::Opening;
use crate::stability::suspension_set;
use formwork_mesh::TriMesh;
use formwork_physics::{BendingStiffness, MembraneModel, STANDARD_GRAVITY};
use formwork_physics::{
    Cable, Hydrostatic, Load, Material, Model, PhysicsError, PlaneSupport, StringSupport,
};

/// Density of liquid plaster used when none is given, kg/m³.
pub const PLASTER_DENSITY: f64 = 1800.0;

/// The design variables.
#[derive(Clone, Debug, PartialEq)]
pub struct Params {
    /// Panel vertex coordinates X, m, panels concatenated (see [`Problem::panel_ranges`]).
    pub panel: Vec<Point2<f64>>,
    /// Orientation d: up during the cast, model frame.
    pub up: Unit<Vector3<f64>>,
    /// String rest lengths ℓ, m, in the order of the design's strings.
    pub rest_lengths: Vec<f64>,
    /// Cable rest lengths L⁰, m, in the order of the design's cables.
    pub cable_rest_lengths: Vec<f64>,
    /// Plane offsets δ along each plane's normal from the design's point, m.
    pub plane_offsets: Vec<f64>,
}

impl Params {
    /// The support variables as one vector: string lengths, cable lengths, plane
    /// offsets (m).
    pub fn support_values(&self) -> Vec<f64> {
        let mut v = self.rest_lengths.clone();
        v.extend(&self.cable_rest_lengths);
        v.extend(&self.plane_offsets);
        v
    }

    /// Sets the support variables from `v`, laid out as [`Params::support_values`].
    pub fn set_support_values(&mut self, v: &[f64]) {
        let (s, rest) = v.split_at(self.rest_lengths.len());
        let (c, p) = rest.split_at(self.cable_rest_lengths.len());
        self.rest_lengths.copy_from_slice(s);
        self.cable_rest_lengths.copy_from_slice(c);
        self.plane_offsets.copy_from_slice(p);
    }
}

/// Physical constants of the cast.
#[derive(Clone, Debug)]
pub struct Physical {
    /// Fabric.
    pub material: Material,
    /// Liquid density, kg/m³.
    pub density: f64,
    /// Suspension band ε as a fraction of the bounding-box diagonal.
    pub epsilon_rel: f64,
    /// Membrane law (StVK by default; the tension-field relaxation lets fabric
    /// wrinkle instead of carrying compression).
    pub membrane: MembraneModel,
    /// Bending stiffness of the fabric ([`formwork_physics::bending`], N·m; off by
    /// default), frozen at the target's sewn mesh.
    pub bending: BendingStiffness,
    /// Fill head H: the liquid surface stands H above the top of the suspension set
    /// (a funnel or standpipe), m, ≥ 0; 0 by default.
    pub fill_head_m: f64,
}

impl Default for Physical {
    fn default() -> Self {
        Self {
            material: Material::cotton(),
            density: PLASTER_DENSITY,
            epsilon_rel: 0.02,
            membrane: MembraneModel::default(),
            bending: BendingStiffness::Off,
            fill_head_m: 0.0,
        }
    }
}

/// A string of the design, without its (variable) rest length.
#[derive(Clone, Debug)]
struct StringTemplate {
    anchor: Vector3<f64>,
    vertex: usize,
    ea_n: f64,
}

/// A cable of the design, without its (variable) rest length.
#[derive(Clone, Debug)]
struct CableTemplate {
    vertices: Vec<usize>,
    ea_n: f64,
}

/// Everything about one design that the variables do not change.
#[derive(Clone, Debug)]
pub struct Problem {
    /// The target surface (the sewn mesh), m.
    pub target: TriMesh,
    /// Physical constants.
    pub physical: Physical,
    /// Objective weights.
    pub weights: Weights,
    /// Where each panel's vertices sit in [`Params::panel`].
    pub layout: PanelLayout,
    /// Index range of each panel's vertices in [`Params::panel`].
    pub panel_ranges: Vec<std::ops::Range<usize>>,
    /// For every sewn face, the indices in [`Params::panel`] of its rest corners.
    pub face_rest: Vec<[usize; 3]>,
    /// Seams with sides as indices into [`Params::panel`].
    pub seams: Vec<objective::Seam>,
    /// Each panel's boundary loop, counter-clockwise, as indices into
    /// [`Params::panel`] (empty for a panel that is not a disk).
    pub boundaries: Vec<Vec<usize>>,
    /// Per panel, whether [`Problem::outlines_simple`] holds its outline: true
    /// unless the outline is already not simple in the design the problem was
    /// built from (a slit into a concave corner of a flat-faced part, whose two
    /// sides flatten onto each other, touches itself from the start; holding it
    /// would refuse every step that moves that panel).
    pub outline_held: Vec<bool>,
    /// The target's pour opening when it is open-top ([`crate::opening`]): such a
    /// target hangs from its opening's ring, so its orientation is held where
    /// the search started it (on the opening's axis) and is no variable.
    pub opening: Option<Opening>,
    strings: Vec<StringTemplate>,
    cables: Vec<CableTemplate>,
    /// Planes at offset 0.
    planes: Vec<PlaneSupport>,
}

impl Problem {
    /// The problem of `design` (assumed valid, see [`Design::validate`]).
    pub fn new(design: &Design, physical: Physical, weights: Weights) -> Self {
        let target = design.mesh.to_trimesh();
        // A valid design's sewn mesh is a manifold, so its topology builds.
        let opening = Opening::of(&target).ok().flatten();
        let layout = PanelLayout::of(design);
        let panel_ranges = design
            .panels
            .iter()
            .enumerate()
            .map(|(p, panel)| {
                let start = layout.index(p, 0);
                start..start + panel.vertices_2d.len()
            })
            .collect();
        let face_rest = design
            .face_owners()
            .into_iter()
            .map(|(p, t)| design.panels[p].triangles[t].map(|k| layout.index(p, k)))
            .collect();
        let seams = layout.seams(design);
        let boundaries: Vec<Vec<usize>> = (design.panels.iter().enumerate())
            .map(|(p, panel)| {
                crate::panels::remesh::boundary_loop(panel).map_or_else(
                    |_| Vec::new(),
                    |l| l.into_iter().map(|k| layout.index(p, k)).collect(),
                )
            })
            .collect();
        let start = layout.coordinates(design);
        let outline_held = boundaries
            .iter()
            .map(|b| outline_simple(b, &start))
            .collect();
        let strings = design
            .supports
            .strings
            .iter()
            .map(|s| StringTemplate {
                anchor: Vector3::from(s.anchor),
                vertex: s.vertex,
                ea_n: s.stiffness * s.rest_length,
            })
            .collect();
        let cables = design
            .supports
            .cables
            .iter()
            .map(|c| CableTemplate {
                vertices: c.vertices.clone(),
                ea_n: c.stiffness * c.rest_length,
            })
            .collect();
        let planes = design
            .supports
            .planes
            .iter()
            .map(|p| PlaneSupport {
                origin: Vector3::from(p.point),
                normal: Vector3::from(p.normal),
                stiffness_n_per_m: p.stiffness,
                contact: (!p.contact.is_empty()).then(|| p.contact.clone()),
            })
            .collect();
        Self {
            target,
            physical,
            weights,
            layout,
            panel_ranges,
            face_rest,
            seams,
            boundaries,
            outline_held,
            opening,
            strings,
            cables,
            planes,
        }
    }

    /// The variables as `design` holds them (orientation: its own, else `up`).
    pub fn params_of(&self, design: &Design, up: Unit<Vector3<f64>>) -> Params {
        Params {
            panel: self.layout.coordinates(design),
            up: design
                .orientation
                .as_ref()
                .and_then(|o| Unit::try_new(Vector3::from(o.up), 1e-12))
                .unwrap_or(up),
            rest_lengths: design
                .supports
                .strings
                .iter()
                .map(|s| s.rest_length)
                .collect(),
            cable_rest_lengths: design
                .supports
                .cables
                .iter()
                .map(|c| c.rest_length)
                .collect(),
            plane_offsets: vec![0.0; design.supports.planes.len()],
        }
    }

    /// Writes `params` back into `design` (panel coordinates, orientation, string
    /// and cable lengths with their stiffness EA/ℓ following, plane points moved
    /// by their offsets).
    pub fn store(&self, params: &Params, design: &mut Design, stability: Option<f64>) {
        self.layout.store(&params.panel, design);
        design.orientation = Some(crate::model::Orientation {
            up: [params.up.x, params.up.y, params.up.z],
            stability,
            filtered: None,
        });
        let supports = &mut design.supports;
        // Strings, then cables: a cord's length and its stiffness EA/ℓ.
        let cords = (supports.strings.iter_mut())
            .map(|s| (&mut s.rest_length, &mut s.stiffness))
            .zip(self.strings.iter().map(|t| t.ea_n))
            .chain(
                (supports.cables.iter_mut())
                    .map(|c| (&mut c.rest_length, &mut c.stiffness))
                    .zip(self.cables.iter().map(|t| t.ea_n)),
            );
        let lengths = params.rest_lengths.iter().chain(&params.cable_rest_lengths);
        for (((length, stiffness), ea_n), &l) in cords.zip(lengths) {
            *length = l;
            *stiffness = ea_n / l;
        }
        for ((p, t), &o) in supports
            .planes
            .iter_mut()
            .zip(&self.planes)
            .zip(&params.plane_offsets)
        {
            let q = t.origin + t.normal * o;
            p.point = [q.x, q.y, q.z];
        }
    }

    /// The bounding-box diagonal D of the target, m.
    pub fn diag(&self) -> f64 {
        self.target.diag()
    }

    /// Ψ for orientation `up`.
    pub fn suspended(&self, up: &Unit<Vector3<f64>>) -> Vec<usize> {
        suspension_set(
            &self.target.positions,
            up,
            self.physical.epsilon_rel * self.diag(),
        )
    }

    /// Among `suspended`, the vertex that sets the fill level (the highest along `up`).
    pub fn rim_vertex(&self, up: &Unit<Vector3<f64>>, suspended: &[usize]) -> usize {
        let h = |v: usize| self.target.positions[v].coords.dot(up);
        suspended
            .iter()
            .copied()
            .max_by(|&a, &b| h(a).total_cmp(&h(b)).then(b.cmp(&a)))
            .unwrap_or(0)
    }

    /// Rest corners of every sewn face under `params`, m.
    pub fn rest(&self, params: &Params) -> Vec<[Vector2<f64>; 3]> {
        self.face_rest
            .iter()
            .map(|f| f.map(|k| params.panel[k].coords))
            .collect()
    }

    /// The physical model for `params`, hung with `suspended` held at the target.
    pub fn model(&self, params: &Params, suspended: &[usize]) -> Result<Model, PhysicsError> {
        let mut model = Model::new(
            &self.target.positions,
            self.target.faces.clone(),
            self.rest(params),
            &self.physical.material,
            suspended,
        )?;
        model.set_membrane_model(self.physical.membrane);
        let bending = self.physical.bending.resolve(&self.physical.material);
        model.set_bending(&self.target.positions, bending)?;
        let rim = self.rim_vertex(&params.up, suspended);
        model.set_load(Load::Hydrostatic(Hydrostatic {
            density: self.physical.density,
            gravity: STANDARD_GRAVITY,
            up: params.up.into_inner(),
            fill_level: self.target.positions[rim].coords.dot(&params.up)
                + self.physical.fill_head_m,
        }))?;
        for (t, &l) in self.strings.iter().zip(&params.rest_lengths) {
            model.add_string(StringSupport {
                anchor: t.anchor,
                attachment: vec![(t.vertex, 1.0)],
                rest_length_m: l,
                ea_n: t.ea_n,
            })?;
        }
        for (t, &l) in self.cables.iter().zip(&params.cable_rest_lengths) {
            model.add_cable(Cable {
                vertices: t.vertices.clone(),
                rest_length_m: l,
                ea_n: t.ea_n,
            })?;
        }
        for (t, &o) in self.planes.iter().zip(&params.plane_offsets) {
            model.add_plane(PlaneSupport {
                origin: t.origin + t.normal * o,
                ..t.clone()
            })?;
        }
        Ok(model)
    }

    /// The objective for orientation `up` with suspension set `suspended`.
    pub fn objective(
        &self,
        up: Unit<Vector3<f64>>,
        suspended: Vec<usize>,
    ) -> Result<Objective, ObjectiveError> {
        Objective::new(
            self.target.clone(),
            self.seams.clone(),
            self.weights,
            Orientation { up, suspended },
        )
    }

    /// Whether every panel's outline under `params` is a simple counter-clockwise
    /// polygon: no triangle flips (see [`Problem::worst_aspect`]) and yet two far
    /// parts of a panel can come to overlap in the plane, a pattern that cannot be
    /// cut from one piece of fabric.
    /// A panel whose outline is not simple in the starting design
    /// ([`Problem::outline_held`]) may keep touching itself but not cross: its
    /// outline must still pass the cutting pattern's own test
    /// ([`formwork_mesh::polygon::is_simple`] after merging coincident points).
    pub fn outlines_simple(&self, params: &Params) -> bool {
        self.boundaries
            .iter()
            .zip(&self.outline_held)
            .filter(|(b, _)| !b.is_empty())
            .all(|(b, held)| {
                if *held {
                    return outline_simple(b, &params.panel);
                }
                let poly: Vec<Point2<f64>> = b.iter().map(|&k| params.panel[k]).collect();
                let scale = poly.iter().map(|p| p.coords.amax()).fold(0.0, f64::max);
                let merged = formwork_mesh::outline::dedup_loop(&poly, 1e-12 * scale);
                merged.len() >= 3 && formwork_mesh::polygon::is_simple(&merged)
            })
    }

    /// Largest aspect ratio ([`aspect`], 1 for equilateral)
    /// over the panel triangles under `params`; infinite for a flipped one.
    pub fn worst_aspect(&self, params: &Params) -> f64 {
        self.rest(params).iter().map(aspect).fold(1.0, f64::max)
    }
}

/// Whether the loop `b` of panel coordinates `panel` is a simple counter-clockwise
/// polygon.
fn outline_simple(b: &[usize], panel: &[Point2<f64>]) -> bool {
    let poly: Vec<Vector2<f64>> = b.iter().map(|&k| panel[k].coords).collect();
    crate::panels::metrics::is_simple_ccw_polygon(&poly)
}

/// Aspect ratio of a 2-D triangle ([`crate::panels::metrics::aspect_ratio`]: 1 for
/// equilateral, infinite when clockwise or degenerate).
pub fn aspect(r: &[Vector2<f64>; 3]) -> f64 {
    crate::panels::metrics::aspect_ratio(r[0].into(), r[1].into(), r[2].into())
}
