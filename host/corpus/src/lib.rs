//! A generated corpus of shapes for formwork, deterministic from a seed, and the
//! corpus run that plans each of them.
//!
//! The corpus is [`COUNT`] shapes in eight [`Family`]s: smooth blobs, genus 1–3
//! handles, sharp and rounded extruded glyphs, flat-faced furniture, thin parts,
//! pockets and open-top vessels. Shape `i` of seed `s` is drawn from a xorshift
//! generator seeded by (s, i, attempt) alone, so any subset can be made without the
//! rest. Implicit solids are polygonized by marching tetrahedra ([`tetra`]) and
//! remeshed by formwork's remesher; box solids ([`cells`]), prisms ([`extrude`]) and
//! vessels ([`vessel`]) are meshed exactly, long thin triangles and all, as a CAD
//! export would be. Each shape is scaled so its longest side is its drawn size
//! (0.2–1.0 m), stands on z = 0, and is checked: one component, closed (or one rim
//! for a vessel), oriented outward, and of the genus it was built with (Euler
//! characteristic V − E + F = 2 − 2g − b); a draw that fails the check is drawn
//! again. Files are written as OBJ, STL, PLY and OFF in turn (binary and ASCII
//! flavours alternating) so that every intake reader is exercised.

pub mod cells;
pub mod extrude;
pub mod families;
pub mod field;
pub mod glyphs;
pub mod run;
pub mod tetra;
pub mod vessel;

pub use families::Family;

use families::{Draw, Geometry};
use formwork::mesh::intake::{self, LoadOptions, RawMesh};
use formwork::mesh::write::{encode, Encoding};
use formwork::mesh::{remesh, RemeshOptions, Topology, TriMesh};
use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_xorshift::XorShiftRng;
use std::path::{Path, PathBuf};

/// Shapes per family, in [`Family::ALL`] order.
pub const PER_FAMILY: [usize; 8] = [8, 9, 8, 8, 9, 8, 6, 6];

/// Shapes in the corpus: the sum of [`PER_FAMILY`].
pub const COUNT: usize = {
    let (mut i, mut n) = (0, 0);
    while i < PER_FAMILY.len() {
        n += PER_FAMILY[i];
        i += 1;
    }
    n
};

/// Smallest and largest drawn size (longest bounding-box side), m.
pub const SIZES_M: (f64, f64) = (0.2, 1.0);

/// How finely shapes are meshed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quality {
    /// Grid cells across an implicit solid's longest side (at least: see
    /// `detail_cells`).
    pub cells: usize,
    /// Grid cells across an implicit solid's smallest feature (a thin part's radius).
    pub detail_cells: f64,
    /// Vertices the polygonized implicit solids are remeshed to.
    pub vertices: usize,
}

impl Default for Quality {
    /// The corpus as the run plans it: 64 cells, 2.5 across a detail, 4000 vertices.
    fn default() -> Self {
        Self {
            cells: 64,
            detail_cells: 2.5,
            vertices: 4000,
        }
    }
}

impl Quality {
    /// A coarse corpus for quick tests: 32 cells, 1.5 across a detail, 1200 vertices.
    pub fn coarse() -> Self {
        Self {
            cells: 32,
            detail_cells: 1.5,
            vertices: 1200,
        }
    }
}

/// One corpus shape.
#[derive(Clone, Debug)]
pub struct Shape {
    /// Its index in the corpus.
    pub index: usize,
    /// File stem: index, family and variant.
    pub name: String,
    /// Its family.
    pub family: Family,
    /// The variant drawn (e.g. "chair", "letter E, rounded").
    pub variant: String,
    /// The surface, m, outward.
    pub mesh: TriMesh,
    /// Genus by construction (checked).
    pub genus: usize,
    /// Open at its rim (plan it with `--open-top`).
    pub open_top: bool,
    /// Longest bounding-box side, m.
    pub size: f64,
}

/// Why a shape could not be made.
#[derive(Debug, thiserror::Error)]
pub enum CorpusError {
    /// No draw passed the checks.
    #[error("shape {index} ({family:?}): no draw passed the checks; the last: {reason}")]
    Draw {
        /// Corpus index.
        index: usize,
        /// Family.
        family: Family,
        /// The last check that failed.
        reason: String,
    },
    /// An index past the corpus.
    #[error("shape index {0} is past the corpus ({COUNT} shapes)")]
    Index(usize),
    /// Writing a file failed.
    #[error("writing {file}: {source}")]
    Io {
        /// The file.
        file: String,
        /// The cause.
        source: std::io::Error,
    },
}

/// The family and its variant number of corpus index `i`.
pub fn slot(i: usize) -> Option<(Family, usize)> {
    let mut start = 0;
    for (f, &n) in Family::ALL.iter().zip(&PER_FAMILY) {
        if i < start + n {
            return Some((*f, i - start));
        }
        start += n;
    }
    None
}

/// Shape `index` of the corpus of `seed`, meshed at `quality`.
pub fn shape(seed: u64, index: usize, quality: Quality) -> Result<Shape, CorpusError> {
    let (family, k) = slot(index).ok_or(CorpusError::Index(index))?;
    let mut reason = String::new();
    for attempt in 0..8u64 {
        let mut rng = XorShiftRng::seed_from_u64(
            seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ ((index as u64) << 8) ^ attempt,
        );
        let size = rng.random_range(SIZES_M.0..SIZES_M.1);
        let draw = families::draw(family, k, &mut rng);
        match make(draw, size, quality) {
            Ok((mesh, draw)) => {
                let slug: String = draw
                    .variant
                    .chars()
                    .map(|c| {
                        if c.is_ascii_alphanumeric() {
                            c.to_ascii_lowercase()
                        } else {
                            '_'
                        }
                    })
                    .collect();
                return Ok(Shape {
                    index,
                    name: format!("{index:02}-{}-{slug}", family.name()),
                    family,
                    variant: draw.variant,
                    mesh,
                    genus: draw.genus,
                    open_top: draw.open_top,
                    size,
                });
            }
            Err(why) => reason = why,
        }
    }
    Err(CorpusError::Draw {
        index,
        family,
        reason,
    })
}

/// Every shape of the corpus of `seed`.
pub fn corpus(seed: u64, quality: Quality) -> Result<Vec<Shape>, CorpusError> {
    use rayon::prelude::*;
    (0..COUNT)
        .into_par_iter()
        .map(|i| shape(seed, i, quality))
        .collect()
}

/// Mesh, scale, place and check one draw.
fn make(draw: Draw, size: f64, quality: Quality) -> Result<(TriMesh, Draw), String> {
    let (mut mesh, implicit) = match &draw.geometry {
        Geometry::Implicit {
            field,
            lo,
            hi,
            detail,
        } => {
            let extent = (hi - lo).max();
            let cell = (extent / quality.cells as f64).min(detail / quality.detail_cells);
            (
                largest_component(tetra::polygonize(field, *lo, *hi, cell)),
                true,
            )
        }
        Geometry::Mesh(m) => (m.clone(), false),
    };
    place(&mut mesh, size);
    if implicit {
        mesh = remesh(
            &mesh,
            &RemeshOptions {
                target_vertices: Some(quality.vertices),
                ..RemeshOptions::default()
            },
        )
        .map_err(|e| format!("remesh: {e}"))?
        .mesh;
        place(&mut mesh, size);
    }
    let mesh = as_read(&mesh, draw.open_top)?;
    check(&mesh, draw.genus, draw.open_top)?;
    Ok((mesh, draw))
}

/// Centre the mesh over the origin, stand it on z = 0 and scale its longest
/// bounding-box side to `size` (m).
fn place(mesh: &mut TriMesh, size: f64) {
    let (lo, hi) = mesh.bbox();
    mesh.translate(&Vector3::new(
        -0.5 * (lo.x + hi.x),
        -0.5 * (lo.y + hi.y),
        -lo.z,
    ));
    mesh.scale(size / (hi - lo).max());
}

/// The mesh as intake reads it back from any of the formats: coordinates rounded to
/// f32 (binary STL's precision), then welded and validated by formwork's intake,
/// which must not have to turn a face.
fn as_read(mesh: &TriMesh, open_top: bool) -> Result<TriMesh, String> {
    let raw = RawMesh {
        positions: mesh
            .positions
            .iter()
            .map(|p| [p.x, p.y, p.z].map(|c| c as f32 as f64))
            .collect(),
        faces: mesh.faces.clone(),
    };
    let opts = LoadOptions {
        open_top,
        ..LoadOptions::default()
    };
    let loaded = intake::from_raw(raw, "corpus shape", &opts).map_err(|e| e.to_string())?;
    if loaded.report.flipped_faces > 0 || loaded.report.flipped_orientation {
        return Err("intake had to turn faces outward".to_string());
    }
    Ok(loaded.mesh)
}

/// One component, closed or (open_top) with one boundary loop, of genus `genus`,
/// enclosing positive (capped) volume.
pub fn check(mesh: &TriMesh, genus: usize, open_top: bool) -> Result<(), String> {
    let topo = Topology::new(mesh).map_err(|e| e.to_string())?;
    if topo.components() != 1 {
        return Err(format!("{} components", topo.components()));
    }
    let loops = topo.boundary_loops().len();
    if loops != usize::from(open_top) {
        return Err(format!("{loops} boundary loops"));
    }
    let chi = 2 - 2 * genus as i64 - loops as i64;
    if topo.euler_characteristic() != chi {
        return Err(format!(
            "Euler characteristic {} where genus {genus} needs {chi}",
            topo.euler_characteristic()
        ));
    }
    let volume = formwork::mesh::intake::validate::capped_volume(mesh, topo.boundary_loops());
    if volume <= 0.0 {
        return Err(format!(
            "volume {volume:.3e} m³ is not positive: faces point inward"
        ));
    }
    Ok(())
}

/// The faces of the component with the most faces (a polygonized field may leave
/// specks apart from the solid), vertices renumbered.
fn largest_component(mesh: TriMesh) -> TriMesh {
    let Ok(topo) = Topology::new(&mesh) else {
        return mesh;
    };
    let mut count = vec![0usize; topo.components()];
    for &c in topo.face_components() {
        count[c] += 1;
    }
    let keep = (0..count.len()).max_by_key(|&c| count[c]).unwrap_or(0);
    let mut index = vec![usize::MAX; mesh.positions.len()];
    let mut positions = Vec::new();
    let mut faces = Vec::new();
    for (f, face) in mesh.faces.iter().enumerate() {
        if topo.face_components()[f] != keep {
            continue;
        }
        faces.push(face.map(|v| {
            if index[v] == usize::MAX {
                index[v] = positions.len();
                positions.push(mesh.positions[v]);
            }
            index[v]
        }));
    }
    TriMesh::new(positions, faces)
}

/// The encoding shape `index` is written in: OBJ, STL, PLY, OFF in turn, the STL
/// and PLY flavours alternating between binary and ASCII.
pub fn encoding(index: usize) -> (Encoding, &'static str) {
    let round = index / 4;
    match index % 4 {
        0 => (Encoding::Obj, "obj"),
        1 if round.is_multiple_of(2) => (Encoding::StlBinary, "stl"),
        1 => (Encoding::StlAscii, "stl"),
        2 => match round % 3 {
            0 => (Encoding::PlyLittle, "ply"),
            1 => (Encoding::PlyAscii, "ply"),
            _ => (Encoding::PlyBig, "ply"),
        },
        _ => (Encoding::Off, "off"),
    }
}

/// One line of the corpus manifest (`corpus.json`).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Entry {
    /// Corpus index.
    pub index: usize,
    /// File stem.
    pub name: String,
    /// File name inside the corpus directory.
    pub file: String,
    /// Family.
    pub family: Family,
    /// Variant drawn.
    pub variant: String,
    /// Genus by construction.
    pub genus: usize,
    /// Plan with `--open-top`.
    pub open_top: bool,
    /// Longest side, m.
    pub size_m: f64,
    /// Vertices in the file.
    pub vertices: usize,
    /// Triangles in the file.
    pub faces: usize,
}

/// Write `shapes` into `dir` (created if missing) with the manifest `corpus.json`;
/// returns the manifest's entries.
pub fn write(shapes: &[Shape], dir: &Path) -> Result<Vec<Entry>, CorpusError> {
    let io = |file: &Path| {
        let file = file.display().to_string();
        move |source| CorpusError::Io { file, source }
    };
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let mut entries = Vec::new();
    for s in shapes {
        let (enc, ext) = encoding(s.index);
        let file = format!("{}.{ext}", s.name);
        let path: PathBuf = dir.join(&file);
        formwork::atomic::write_atomic(&path, &encode(&s.mesh, enc)).map_err(io(&path))?;
        entries.push(Entry {
            index: s.index,
            name: s.name.clone(),
            file,
            family: s.family,
            variant: s.variant.clone(),
            genus: s.genus,
            open_top: s.open_top,
            size_m: s.size,
            vertices: s.mesh.positions.len(),
            faces: s.mesh.faces.len(),
        });
    }
    let manifest = dir.join("corpus.json");
    let json = serde_json::to_vec_pretty(&entries).expect("entries serialize");
    formwork::atomic::write_atomic(&manifest, &json).map_err(io(&manifest))?;
    Ok(entries)
}
