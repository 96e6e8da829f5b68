//! The design data model: what every stage after segmentation reads and writes.
//!
//! A [`Design`] is the sewn container. Its [`SewnMesh`] is the closed 3-D surface
//! (N vertices, metres); every sewn face belongs to exactly one [`Panel`], a flat piece
//! of fabric with its own 2-D vertices (metres, x = warp, y = weft). A sewn vertex on a
//! seam appears once in the sewn mesh and once in each panel that meets there. The
//! [`Seam`]s say which panel boundary vertices are sewn together. Orientation and
//! supports are slots that later stages fill.
//!
//! The serialized form (`design.json`) is versioned by [`SCHEMA_VERSION`]; a reader
//! rejects any other version with [`ModelError::UnsupportedVersion`], and saving is
//! atomic (temporary file in the same directory, then rename).

mod support_check;
mod validate;

pub use support_check::{SupportField, SupportId, SupportRef, ValueProblem, UNIT_NORMAL_TOLERANCE};

use formwork_mesh::TriMesh;
use nalgebra::Point3;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Version of the `design.json` layout this build reads and writes.
pub const SCHEMA_VERSION: u32 = 1;

/// Tag in the `format` field that marks a file as a formwork design.
pub const FORMAT_TAG: &str = "formwork-design";

/// A design file that was rejected, or could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// Reading or writing the file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The file is not JSON or does not have the design layout.
    #[error("{path}: not a design file: {cause}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// What the parser said.
        cause: String,
    },
    /// The file declares a schema version this build does not read.
    #[error("{path}: design schema version {found} is not supported (this build reads version {SCHEMA_VERSION})")]
    UnsupportedVersion {
        /// The file.
        path: PathBuf,
        /// The version in the file.
        found: u64,
    },
    /// The design is structurally inconsistent.
    #[error("invalid design: {what} (at {at})")]
    Invalid {
        /// What is wrong.
        what: String,
        /// Where (panel, seam, face or vertex index).
        at: String,
    },
    /// A support refers to a sewn vertex the mesh does not have.
    #[error("invalid design: {support} refers to sewn vertex {vertex}, but the mesh has {vertices} vertices")]
    SupportVertex {
        /// The support and the position of the reference in it.
        support: SupportRef,
        /// The vertex index it names.
        vertex: usize,
        /// Vertices of the sewn mesh.
        vertices: usize,
    },
    /// A cable loop with fewer than three vertices (it encloses nothing).
    #[error("invalid design: cable {cable} has {points} vertices, a loop needs at least 3")]
    ShortCable {
        /// Index in [`Supports::cables`].
        cable: usize,
        /// Vertices in its loop.
        points: usize,
    },
    /// A support's number the physics cannot use (non-finite, not positive, a
    /// normal that is not a unit vector).
    #[error("invalid design: {support} {field} {problem}")]
    SupportValue {
        /// The support.
        support: SupportId,
        /// Its field.
        field: SupportField,
        /// What is wrong with it.
        problem: ValueProblem,
    },
}

/// The sewn 3-D surface: the union of all panel triangles with seam vertices shared.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SewnMesh {
    /// Vertex positions, m (design frame).
    pub positions: Vec<[f64; 3]>,
    /// Triangles as indices into `positions`, counter-clockwise seen from outside.
    pub faces: Vec<[usize; 3]>,
}

impl SewnMesh {
    /// The surface as a [`TriMesh`], m.
    pub fn to_trimesh(&self) -> TriMesh {
        TriMesh::new(
            self.positions.iter().map(|p| Point3::from(*p)).collect(),
            self.faces.clone(),
        )
    }
}

/// One flat fabric panel.
///
/// Invariant: for every panel triangle `t`,
/// `mesh.faces[sewn_faces[t]] == triangles[t].map(|k| sewn_vertices[k])`, so the
/// 2-D triangle is the rest (material) shape of that sewn face, with the same corner
/// order. Triangles are counter-clockwise in the panel plane.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Panel {
    /// Panel id: its index in [`Design::panels`].
    pub id: usize,
    /// Flat vertex coordinates, m; x is the warp direction of the fabric, y the weft.
    pub vertices_2d: Vec<[f64; 2]>,
    /// Triangles as indices into `vertices_2d`, counter-clockwise.
    pub triangles: Vec<[usize; 3]>,
    /// For each panel vertex, the sewn vertex it becomes.
    pub sewn_vertices: Vec<usize>,
    /// For each panel triangle, the sewn face it becomes.
    pub sewn_faces: Vec<usize>,
}

/// Two boundary polylines, one in each of two panels, sewn together point by point.
///
/// `sides[0][i]` (a vertex of panel `panels[0]`) is sewn to `sides[1][i]` (a vertex of
/// panel `panels[1]`); both become sewn vertex `sewn_vertices[i]`. The order follows
/// the boundary of `panels[0]` counter-clockwise (so it runs clockwise on `panels[1]`).
/// A closed seam (the whole boundary of both panels) does not repeat its first vertex.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Seam {
    /// Seam id: its index in [`Design::seams`].
    pub id: usize,
    /// The two panel ids, `panels[0] < panels[1]`.
    pub panels: [usize; 2],
    /// Panel-local vertex indices of the two sides, equal lengths, in correspondence.
    pub sides: [Vec<usize>; 2],
    /// The sewn vertex of each seam point.
    pub sewn_vertices: Vec<usize>,
    /// True when the seam is a closed loop (last point joins the first).
    pub closed: bool,
}

/// The hanging orientation, filled by the orientation stage.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Orientation {
    /// Unit vector `d`, pointing up (against gravity) during the cast, design frame.
    pub up: [f64; 3],
    /// Normalized suspension stability Φ̂(d) in [0, 1], if computed.
    pub stability: Option<f64>,
    /// Whether the compactness filter removed d from the stability map (its
    /// suspended region is too elongated to hang from a simple frame), which
    /// makes `stability` 0 however stable d is; absent when not computed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub filtered: Option<bool>,
}

/// A string from a frame anchor to a sewn vertex (one-sided spring, docs/architecture.md §3).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StringSupport {
    /// Anchor point on the frame, m (design frame).
    pub anchor: [f64; 3],
    /// Attachment sewn vertex.
    pub vertex: usize,
    /// Unloaded length, m.
    pub rest_length: f64,
    /// Axial stiffness EA/ℓ, N/m.
    pub stiffness: f64,
}

/// A tension-only cable along a closed loop of sewn vertices.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CableSupport {
    /// The loop of sewn vertices (the last joins the first).
    pub vertices: Vec<usize>,
    /// Unloaded loop length, m.
    pub rest_length: f64,
    /// Penalty stiffness, N/m.
    pub stiffness: f64,
}

/// A rigid one-sided plane the fabric rests on.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlaneSupport {
    /// A point of the plane, m.
    pub point: [f64; 3],
    /// Unit normal pointing to the allowed side.
    pub normal: [f64; 3],
    /// Penalty stiffness per vertex, N/m.
    pub stiffness: f64,
    /// Sewn vertices the plate can touch (its region); empty: every vertex.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub contact: Vec<usize>,
}

/// External supports, filled by the supports stage (empty before it).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Supports {
    /// Strings from the frame.
    #[serde(default)]
    pub strings: Vec<StringSupport>,
    /// Cables around the fabric.
    #[serde(default)]
    pub cables: Vec<CableSupport>,
    /// Rigid planes.
    #[serde(default)]
    pub planes: Vec<PlaneSupport>,
}

/// The whole design: sewn mesh, panels, seams, orientation and supports.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Design {
    /// The sewn 3-D surface, m.
    pub mesh: SewnMesh,
    /// The flat panels; `panels[i].id == i`.
    pub panels: Vec<Panel>,
    /// The seams; `seams[i].id == i`.
    pub seams: Vec<Seam>,
    /// Hanging orientation, once chosen.
    pub orientation: Option<Orientation>,
    /// External supports.
    pub supports: Supports,
}

/// The on-disk layout: the design plus the format tag and schema version.
#[derive(Serialize, Deserialize)]
struct DesignFile {
    format: String,
    schema_version: u32,
    mesh: SewnMesh,
    panels: Vec<Panel>,
    seams: Vec<Seam>,
    orientation: Option<Orientation>,
    #[serde(default)]
    supports: Supports,
}

impl Design {
    /// For each sewn face, the panel and panel triangle it comes from.
    ///
    /// Assumes a valid design (see [`Design::validate`]).
    pub fn face_owners(&self) -> Vec<(usize, usize)> {
        let mut owner = vec![(usize::MAX, usize::MAX); self.mesh.faces.len()];
        for p in &self.panels {
            for (t, &f) in p.sewn_faces.iter().enumerate() {
                owner[f] = (p.id, t);
            }
        }
        owner
    }

    /// Rest (material) corner coordinates of every sewn face, m, indexed by sewn face,
    /// corners in the order of `mesh.faces[f]`; x = warp. This is the membrane's `X`.
    pub fn rest_triangles(&self) -> Vec<[[f64; 2]; 3]> {
        self.face_owners()
            .into_iter()
            .map(|(p, t)| {
                let panel = &self.panels[p];
                panel.triangles[t].map(|k| panel.vertices_2d[k])
            })
            .collect()
    }

    /// Serializes to the versioned JSON form.
    pub fn to_json(&self) -> String {
        let file = DesignFile {
            format: FORMAT_TAG.to_string(),
            schema_version: SCHEMA_VERSION,
            mesh: self.mesh.clone(),
            panels: self.panels.clone(),
            seams: self.seams.clone(),
            orientation: self.orientation.clone(),
            supports: self.supports.clone(),
        };
        serde_json::to_string(&file).expect("a design of plain numbers always serializes")
    }

    /// Parses and validates the JSON form; `path` only names the source in errors.
    pub fn from_json(text: &str, path: &Path) -> Result<Self, ModelError> {
        let parse = |cause: String| ModelError::Parse {
            path: path.to_path_buf(),
            cause,
        };
        let value: serde_json::Value =
            serde_json::from_str(text).map_err(|e| parse(e.to_string()))?;
        match value.get("format").and_then(|f| f.as_str()) {
            Some(FORMAT_TAG) => {}
            _ => return Err(parse(format!("missing \"format\": \"{FORMAT_TAG}\""))),
        }
        let version = value
            .get("schema_version")
            .and_then(|v| v.as_u64())
            .ok_or_else(|| parse("missing integer \"schema_version\"".into()))?;
        if version != u64::from(SCHEMA_VERSION) {
            return Err(ModelError::UnsupportedVersion {
                path: path.to_path_buf(),
                found: version,
            });
        }
        let file: DesignFile = serde_json::from_value(value).map_err(|e| parse(e.to_string()))?;
        let design = Design {
            mesh: file.mesh,
            panels: file.panels,
            seams: file.seams,
            orientation: file.orientation,
            supports: file.supports,
        };
        design.validate()?;
        Ok(design)
    }

    /// Reads and validates `design.json`.
    pub fn load(path: &Path) -> Result<Self, ModelError> {
        let text = std::fs::read_to_string(path).map_err(|source| ModelError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_json(&text, path)
    }

    /// Writes `design.json` atomically: a temporary file in the same directory, then a
    /// rename, so a reader never sees a half-written design.
    pub fn save(&self, path: &Path) -> Result<(), ModelError> {
        formwork_atomic::write_atomic(path, self.to_json().as_bytes()).map_err(|source| {
            ModelError::Io {
                path: path.to_path_buf(),
                source,
            }
        })
    }
}

#[cfg(test)]
mod tests;
