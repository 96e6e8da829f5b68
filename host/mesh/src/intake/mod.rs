//! Mesh intake: read a file (OBJ, STL, PLY, OFF), convert to metres, weld, validate
//! and orient outward.
//!
//! The pipeline, each step naming the file in its error:
//! 1. parse into a triangle soup ([`RawMesh`]) — polygons are split into fans;
//! 2. reject non-finite coordinates;
//! 3. scale: `units` (mm, cm, m), then `size` (longest bounding-box side, m) if given;
//! 4. weld coincident vertices, drop zero-area and duplicate faces ([`weld`]);
//! 5. make the orientation consistent (flipping faces), reject non-manifold edges
//!    and vertices, more than one component, and boundary loops unless `open_top`;
//! 6. flip everything when the (capped) volume is negative, so faces point outward.

pub mod obj;
pub mod off;
pub mod ply;
pub mod raw;
pub mod stl;
pub mod validate;
pub mod weld;

pub use raw::RawMesh;
pub use weld::WeldReport;

use super::error::MeshError;
use super::TriMesh;
use std::path::Path;

/// Length unit of the coordinates in a file.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Units {
    /// Millimetres (factor 0.001 to metres).
    Mm,
    /// Centimetres (factor 0.01).
    Cm,
    /// Metres (factor 1).
    #[default]
    M,
}

impl Units {
    /// Metres per file unit.
    pub fn metres(self) -> f64 {
        match self {
            Self::Mm => 1e-3,
            Self::Cm => 1e-2,
            Self::M => 1.0,
        }
    }

    /// The unit's symbol as `--units` takes it: "mm", "cm" or "m".
    pub fn symbol(self) -> &'static str {
        match self {
            Self::Mm => "mm",
            Self::Cm => "cm",
            Self::M => "m",
        }
    }
}

impl std::str::FromStr for Units {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "mm" => Ok(Self::Mm),
            "cm" => Ok(Self::Cm),
            "m" => Ok(Self::M),
            other => Err(format!("unknown unit {other:?} (expected mm, cm or m)")),
        }
    }
}

/// The file formats intake reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Wavefront OBJ.
    Obj,
    /// STL, ASCII or binary.
    Stl,
    /// PLY, ASCII or binary.
    Ply,
    /// OFF.
    Off,
}

impl Format {
    /// The format named by a path's extension (case-insensitive).
    pub fn from_path(path: &Path) -> Option<Self> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        Some(match ext.as_str() {
            "obj" => Self::Obj,
            "stl" => Self::Stl,
            "ply" => Self::Ply,
            "off" => Self::Off,
            _ => return None,
        })
    }
}

/// How to interpret and check an input mesh.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LoadOptions {
    /// Unit of the file's coordinates (default metres).
    pub units: Units,
    /// If set, scale uniformly so that the longest bounding-box side is this many
    /// metres (applied after `units`).
    pub size: Option<f64>,
    /// Accept an open surface; its boundary loops become the pour opening(s).
    pub open_top: bool,
}

/// What intake did to the file's mesh on the way in.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct IntakeReport {
    /// The detected format flavour (`stl-binary`, `ply-ascii`, `off`, …).
    pub format: String,
    /// Vertices as read.
    pub vertices_read: usize,
    /// Triangles as read (after splitting polygons).
    pub faces_read: usize,
    /// Metres per file coordinate unit, including any `size` scaling.
    pub scale: f64,
    /// Welding and face clean-up.
    pub weld: WeldReport,
    /// Faces flipped to agree with their neighbours.
    pub flipped_faces: usize,
    /// True when the whole surface was flipped to face outward.
    pub flipped_orientation: bool,
    /// Boundary loops (vertex cycles of the final mesh) used as pour openings; empty
    /// for a closed mesh.
    pub pour_openings: Vec<Vec<usize>>,
}

/// A mesh that passed intake.
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The validated, outward mesh in metres.
    pub mesh: TriMesh,
    /// The file it came from, as given.
    pub file: String,
    /// What intake changed.
    pub report: IntakeReport,
}

/// Read, convert and validate the mesh file at `path`.
pub fn load(path: &Path, opts: &LoadOptions) -> Result<Loaded, MeshError> {
    let name = path.display().to_string();
    let meta = std::fs::metadata(path).map_err(|source| MeshError::Io {
        file: name.clone(),
        source,
    })?;
    if !meta.is_file() {
        return Err(MeshError::NotAFile { file: name });
    }
    let format = Format::from_path(path).ok_or_else(|| MeshError::UnknownFormat {
        file: name.clone(),
        ext: path
            .extension()
            .map(|e| e.to_string_lossy().into_owned())
            .unwrap_or_default(),
    })?;
    let bytes = std::fs::read(path).map_err(|source| MeshError::Io {
        file: name.clone(),
        source,
    })?;
    load_bytes(&bytes, format, &name, opts)
}

/// Parse `bytes` in `format` into a soup, with the format flavour read.
pub fn parse(bytes: &[u8], format: Format) -> Result<(RawMesh, &'static str), MeshError> {
    match format {
        Format::Obj => obj::read(bytes).map(|m| (m, "obj")),
        Format::Stl => stl::read(bytes),
        Format::Ply => ply::read(bytes),
        Format::Off => off::read(bytes).map(|m| (m, "off")),
    }
}

/// Intake of a file's contents already in memory; `name` is used in errors.
pub fn load_bytes(
    bytes: &[u8],
    format: Format,
    name: &str,
    opts: &LoadOptions,
) -> Result<Loaded, MeshError> {
    if bytes.iter().all(u8::is_ascii_whitespace) {
        return Err(MeshError::Empty {
            file: name.to_string(),
        });
    }
    let (raw, kind) = parse(bytes, format).map_err(|e| e.in_file(name))?;
    let mut loaded = from_raw(raw, name, opts)?;
    loaded.report.format = kind.to_string();
    Ok(loaded)
}

/// Steps 2–6 of intake on a soup in file units; `name` is used in errors.
pub fn from_raw(mut raw: RawMesh, name: &str, opts: &LoadOptions) -> Result<Loaded, MeshError> {
    let file = || name.to_string();
    if raw.faces.is_empty() {
        return Err(MeshError::Empty { file: file() });
    }
    if let Some(vertex) = raw.first_non_finite() {
        return Err(MeshError::NonFinite {
            file: file(),
            vertex,
        });
    }
    let mut scale = opts.units.metres();
    if let Some(size) = opts.size {
        if !(size.is_finite() && size > 0.0) {
            return Err(MeshError::Option {
                file: file(),
                option: "--size",
                message: format!("{size} is not a positive length in metres"),
            });
        }
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for f in &raw.faces {
            for &v in f {
                for k in 0..3 {
                    lo[k] = lo[k].min(raw.positions[v][k]);
                    hi[k] = hi[k].max(raw.positions[v][k]);
                }
            }
        }
        let longest = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
        if longest <= 0.0 {
            return Err(MeshError::Degenerate {
                file: file(),
                faces: raw.faces.len(),
            });
        }
        scale = size / longest;
    }
    let (vertices_read, faces_read) = (raw.positions.len(), raw.faces.len());
    for p in &mut raw.positions {
        for c in p.iter_mut() {
            *c *= scale;
        }
    }
    let (mut mesh, weld) = weld::weld(&raw);
    if mesh.faces.is_empty() {
        return Err(MeshError::Degenerate {
            file: file(),
            faces: faces_read,
        });
    }
    let flipped_faces = validate::orient_consistently(&mut mesh).map_err(|e| e.in_file(name))?;
    let topo = validate::check_topology(&mesh, opts.open_top).map_err(|e| e.in_file(name))?;
    let flipped_orientation = validate::capped_volume(&mesh, topo.boundary_loops()) < 0.0;
    if flipped_orientation {
        mesh.flip();
    }
    let pour_openings = if flipped_orientation {
        // Loops run the other way round once the faces are flipped.
        topo.boundary_loops()
            .iter()
            .map(|l| l.iter().rev().copied().collect())
            .collect()
    } else {
        topo.boundary_loops().to_vec()
    };
    tracing::debug!(
        file = name,
        ?weld,
        flipped_faces,
        flipped_orientation,
        "intake"
    );
    Ok(Loaded {
        mesh,
        file: file(),
        report: IntakeReport {
            format: String::new(),
            vertices_read,
            faces_read,
            scale,
            weld,
            flipped_faces,
            flipped_orientation,
            pour_openings,
        },
    })
}
