//! Scene files for `formwork simulate`: a TOML description of one forward
//! problem — mesh (file or primitive) whose vertices are the rest shape,
//! material, load, fixed set and supports — turned into a validated [`Model`].
//!
//! Lengths are metres unless `mesh.units` says otherwise for the mesh file;
//! pressures Pa, densities kg/m³, forces N. The format is documented in docs/simulate.md.

mod sections;

use std::path::Path;

use nalgebra::{Point3, Vector3};

use super::hydrostatic::{Hydrostatic, Pressure, STANDARD_GRAVITY};
use super::material::MaterialTable;
use super::model::{boundary_vertices, top_vertices, Load, Model};
use super::rest::{rest_from_flat, rest_from_surface};
use super::supports::{Cable, PlaneSupport, StringSupport};
use super::PhysicsError;
use formwork_mesh::{MeshError, TriMesh};
use sections::{load_mesh, Either, LoadSection, SceneFile};

/// Why a scene was rejected.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The scene file could not be read.
    #[error("{file}: {source}")]
    Io {
        /// Scene file.
        file: String,
        /// Cause.
        source: std::io::Error,
    },
    /// Not valid TOML or not the scene format.
    #[error("{file}: {message}")]
    Format {
        /// Scene file.
        file: String,
        /// The parser's message (names the key and line).
        message: String,
    },
    /// A value that parses but makes no sense.
    #[error("{file}: {message}")]
    Invalid {
        /// Scene file.
        file: String,
        /// What is wrong, naming the key.
        message: String,
    },
    /// The mesh file was rejected.
    #[error(transparent)]
    Mesh(#[from] MeshError),
    /// The model built from the scene was rejected.
    #[error("{file}: {source}")]
    Physics {
        /// Scene file.
        file: String,
        /// Cause.
        source: PhysicsError,
    },
}

impl SceneError {
    /// Whether the input was at fault (exit 3) rather than I/O (exit 1).
    pub fn is_invalid_input(&self) -> bool {
        match self {
            Self::Io { .. } => false,
            Self::Mesh(m) => m.is_invalid_input(),
            _ => true,
        }
    }
}

/// A loaded scene: the rest mesh (also the start state) and its model.
#[derive(Debug)]
pub struct Scene {
    /// Rest (and start) positions and faces, m.
    pub mesh: TriMesh,
    /// The validated model.
    pub model: Model,
    /// The mesh's source, for reports.
    pub mesh_name: String,
}

fn v3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

impl Scene {
    /// Reads and validates the scene file at `path` (relative paths inside it
    /// are relative to its directory).
    pub fn load(path: &Path) -> Result<Scene, SceneError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            file: file.clone(),
            source,
        })?;
        let base = path.parent().unwrap_or(Path::new("."));
        Self::parse(&text, &file, base)
    }

    /// Parses scene text; `file` names it in errors and `base` resolves paths.
    pub fn parse(text: &str, file: &str, base: &Path) -> Result<Scene, SceneError> {
        let invalid = |message: String| SceneError::Invalid {
            file: file.to_string(),
            message,
        };
        let physics = |source: PhysicsError| SceneError::Physics {
            file: file.to_string(),
            source,
        };
        let s: SceneFile = toml::from_str(text).map_err(|e| SceneError::Format {
            file: file.to_string(),
            message: e.to_string(),
        })?;
        let (mesh, mesh_name) = load_mesh(&s.mesh, base).map_err(|e| match e {
            Either::Mesh(m) => SceneError::Mesh(m),
            Either::Msg(m) => invalid(m),
        })?;

        let mut table = MaterialTable::default();
        if let Some(f) = &s.material.file {
            let p = base.join(f);
            let t = std::fs::read_to_string(&p).map_err(|source| SceneError::Io {
                file: p.display().to_string(),
                source,
            })?;
            table.extend_from_toml(&t).map_err(physics)?;
        }
        let material = match (&s.material.preset, &s.material.explicit) {
            (Some(name), None) => table.get(name).map_err(physics)?.clone(),
            (None, Some(spec)) => spec.build("scene material").map_err(physics)?,
            _ => {
                return Err(invalid(
                    "[material] needs either `preset` or the explicit constants, not both".into(),
                ))
            }
        };

        let x = &mesh.positions;
        let up_for_top = match &s.load {
            LoadSection::Hydrostatic { up, .. } => {
                v3(*up).try_normalize(0.0).unwrap_or_else(Vector3::z)
            }
            LoadSection::Uniform { .. } => Vector3::z(),
        };
        let fixed: Vec<usize> = match (s.fixed.boundary, &s.fixed.vertices, s.fixed.top_within_m) {
            (Some(true), None, None) => boundary_vertices(x.len(), &mesh.faces),
            (None, Some(v), None) => v.clone(),
            (None, None, Some(eps)) if eps.is_finite() && eps >= 0.0 => top_vertices(x, &up_for_top, eps),
            _ => {
                return Err(invalid(
                    "[fixed] needs exactly one of `boundary = true`, `vertices = [...]` or `top_within_m = ε ≥ 0`".into(),
                ))
            }
        };

        let flat = x.iter().all(|p| p.z == 0.0);
        let rest = if flat {
            rest_from_flat(x, &mesh.faces).map_err(physics)?
        } else {
            rest_from_surface(x, &mesh.faces, &v3(s.mesh.warp.unwrap_or([1.0, 0.0, 0.0])))
        };
        let mut model =
            Model::new(x, mesh.faces.clone(), rest, &material, &fixed).map_err(physics)?;
        model.set_membrane_model(s.membrane.model);
        model
            .set_bending(x, s.membrane.bending_n_m)
            .map_err(physics)?;

        let load = match s.load {
            LoadSection::Uniform { pressure_pa } => Load::Pressure(Pressure { pressure_pa }),
            LoadSection::Hydrostatic {
                density_kg_m3,
                up,
                fill_level_m,
                gravity_m_s2,
            } => {
                let up = v3(up)
                    .try_normalize(1e-12)
                    .ok_or_else(|| invalid("[load] `up` must be a non-zero vector".into()))?;
                // The fill level defaults to the rim: the highest fixed vertex.
                let rim = fixed
                    .iter()
                    .map(|&v| x[v].coords.dot(&up))
                    .fold(f64::NEG_INFINITY, f64::max);
                Load::Hydrostatic(Hydrostatic {
                    density: density_kg_m3,
                    gravity: gravity_m_s2.unwrap_or(STANDARD_GRAVITY),
                    up,
                    fill_level: fill_level_m.unwrap_or(rim),
                })
            }
        };
        model.set_load(load).map_err(physics)?;

        for st in &s.strings {
            let attachment = match (st.vertex, st.face, st.barycentric) {
                (Some(v), None, None) => vec![(v, 1.0)],
                (None, Some(f), Some(b)) => {
                    let face = mesh.faces.get(f).ok_or_else(|| {
                        invalid(format!(
                            "[[string]] face {f} out of range ({} faces)",
                            mesh.faces.len()
                        ))
                    })?;
                    (0..3).map(|k| (face[k], b[k])).collect()
                }
                _ => {
                    return Err(invalid(
                        "[[string]] needs `vertex`, or `face` with `barycentric`".into(),
                    ))
                }
            };
            model
                .add_string(StringSupport {
                    anchor: v3(st.anchor_m),
                    attachment,
                    rest_length_m: st.rest_length_m,
                    ea_n: st.ea_n,
                })
                .map_err(physics)?;
        }
        for c in &s.cables {
            if let Some(&v) = c.vertices.iter().find(|&&v| v >= x.len()) {
                return Err(invalid(format!(
                    "[[cable]] vertex {v} out of range ({} vertices)",
                    x.len()
                )));
            }
            let n = c.vertices.len();
            let rest_len = (0..n)
                .map(|i| (x[c.vertices[(i + 1) % n]] - x[c.vertices[i]]).norm())
                .sum();
            model
                .add_cable(Cable {
                    vertices: c.vertices.clone(),
                    rest_length_m: c.rest_length_m.unwrap_or(rest_len),
                    ea_n: c.ea_n,
                })
                .map_err(physics)?;
        }
        for p in &s.planes {
            let normal = v3(p.normal)
                .try_normalize(1e-12)
                .unwrap_or_else(Vector3::zeros);
            model
                .add_plane(PlaneSupport {
                    origin: v3(p.point_m),
                    normal,
                    stiffness_n_per_m: p.stiffness_n_per_m,
                    contact: None,
                })
                .map_err(physics)?;
        }
        Ok(Scene {
            mesh,
            model,
            mesh_name,
        })
    }

    /// The rest vertex nearest the rest centroid (for `center_displacement_m`).
    pub fn centre_vertex(&self) -> usize {
        let x = &self.mesh.positions;
        let c: Vector3<f64> =
            x.iter().map(|p| p.coords).sum::<Vector3<f64>>() / x.len().max(1) as f64;
        let c = Point3::from(c);
        (0..x.len())
            .min_by(|&a, &b| (x[a] - c).norm().total_cmp(&(x[b] - c).norm()))
            .unwrap_or(0)
    }
}

/// ASCII PLY of a deformed state: vertex positions `x` (m) with their
/// displacement from `rest` (ux, uy, uz, m), and per face the principal
/// stretches (lambda1 ≥ lambda2, dimensionless) for the wrinkle map.
pub fn deformed_ply(
    rest: &[Point3<f64>],
    x: &[Point3<f64>],
    faces: &[[usize; 3]],
    stretches: &[[f64; 2]],
) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let _ = write!(
        s,
        "ply\nformat ascii 1.0\ncomment formwork simulate: deformed mesh, metres\nelement vertex {}\n\
         property double x\nproperty double y\nproperty double z\n\
         property double ux\nproperty double uy\nproperty double uz\n\
         element face {}\nproperty list uchar uint vertex_indices\n\
         property double lambda1\nproperty double lambda2\nend_header\n",
        x.len(),
        faces.len()
    );
    for (p, r) in x.iter().zip(rest) {
        let u = p - r;
        let _ = writeln!(s, "{} {} {} {} {} {}", p.x, p.y, p.z, u.x, u.y, u.z);
    }
    for (f, l) in faces.iter().zip(stretches) {
        let _ = writeln!(s, "3 {} {} {} {} {}", f[0], f[1], f[2], l[0], l[1]);
    }
    s
}
