//! The scene file as serde reads it, one struct per TOML section, and the `[mesh]`
//! section turned into a mesh (a mesh file or a primitive).

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::material::MaterialSpec;
use crate::tension_field::MembraneModel;
use formwork_mesh::intake::{self, LoadOptions, Units};
use formwork_mesh::{primitives, MeshError, TriMesh};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct SceneFile {
    pub(super) mesh: MeshSection,
    pub(super) material: MaterialSection,
    #[serde(default)]
    pub(super) membrane: MembraneSection,
    pub(super) load: LoadSection,
    pub(super) fixed: FixedSection,
    #[serde(default, rename = "string")]
    pub(super) strings: Vec<StringSection>,
    #[serde(default, rename = "cable")]
    pub(super) cables: Vec<CableSection>,
    #[serde(default, rename = "plane")]
    pub(super) planes: Vec<PlaneSection>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct MeshSection {
    pub(super) path: Option<PathBuf>,
    pub(super) units: Option<String>,
    pub(super) primitive: Option<String>,
    pub(super) size_m: Option<f64>,
    pub(super) radius_m: Option<f64>,
    pub(super) height_m: Option<f64>,
    pub(super) n: Option<usize>,
    pub(super) segments: Option<usize>,
    pub(super) rings: Option<usize>,
    pub(super) subdivisions: Option<usize>,
    pub(super) capped: Option<bool>,
    pub(super) warp: Option<[f64; 3]>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct MaterialSection {
    pub(super) preset: Option<String>,
    pub(super) file: Option<PathBuf>,
    #[serde(flatten)]
    pub(super) explicit: Option<MaterialSpec>,
}

/// `[membrane] model = "stvk" | "tension_field"` (default: stvk) and
/// `bending_n_m = D` (bending stiffness in N·m, frozen at the scene mesh;
/// default: none).
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct MembraneSection {
    #[serde(default)]
    pub(super) model: MembraneModel,
    pub(super) bending_n_m: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, tag = "kind", rename_all = "lowercase")]
pub(super) enum LoadSection {
    Uniform {
        pressure_pa: f64,
    },
    Hydrostatic {
        density_kg_m3: f64,
        up: [f64; 3],
        fill_level_m: Option<f64>,
        gravity_m_s2: Option<f64>,
    },
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FixedSection {
    pub(super) boundary: Option<bool>,
    pub(super) vertices: Option<Vec<usize>>,
    pub(super) top_within_m: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct StringSection {
    pub(super) anchor_m: [f64; 3],
    pub(super) vertex: Option<usize>,
    pub(super) face: Option<usize>,
    pub(super) barycentric: Option<[f64; 3]>,
    pub(super) rest_length_m: f64,
    pub(super) ea_n: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct CableSection {
    pub(super) vertices: Vec<usize>,
    pub(super) rest_length_m: Option<f64>,
    pub(super) ea_n: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct PlaneSection {
    pub(super) point_m: [f64; 3],
    pub(super) normal: [f64; 3],
    pub(super) stiffness_n_per_m: f64,
}

pub(super) enum Either {
    Mesh(MeshError),
    Msg(String),
}

fn need<T>(v: Option<T>, key: &str, prim: &str) -> Result<T, Either> {
    v.ok_or_else(|| Either::Msg(format!("[mesh] primitive `{prim}` needs `{key}`")))
}

pub(super) fn load_mesh(m: &MeshSection, base: &Path) -> Result<(TriMesh, String), Either> {
    match (&m.path, &m.primitive) {
        (Some(p), None) => {
            let units: Units = match &m.units {
                Some(u) => u
                    .parse()
                    .map_err(|e: String| Either::Msg(format!("[mesh] units: {e}")))?,
                None => Units::M,
            };
            let path = base.join(p);
            let opts = LoadOptions {
                units,
                size: None,
                open_top: true,
            };
            let loaded = intake::load(&path, &opts).map_err(Either::Mesh)?;
            Ok((loaded.mesh, loaded.file))
        }
        (None, Some(name)) => {
            let pos = |v: Option<f64>, key: &str| match v {
                Some(x) if x.is_finite() && x > 0.0 => Ok(x),
                Some(x) => Err(Either::Msg(format!(
                    "[mesh] `{key}` must be positive (got {x})"
                ))),
                None => Err(Either::Msg(format!(
                    "[mesh] primitive `{name}` needs `{key}`"
                ))),
            };
            let mesh = match name.as_str() {
                "grid_square" => {
                    primitives::grid_square(pos(m.size_m, "size_m")?, need(m.n, "n", name)?)
                }
                "icosphere" => primitives::icosphere(
                    pos(m.radius_m, "radius_m")?,
                    need(m.subdivisions, "subdivisions", name)?,
                ),
                "cylinder" => primitives::cylinder(
                    pos(m.radius_m, "radius_m")?,
                    pos(m.height_m, "height_m")?,
                    need(m.segments, "segments", name)?,
                    need(m.rings, "rings", name)?,
                    m.capped.unwrap_or(true),
                ),
                other => {
                    return Err(Either::Msg(format!(
                        "[mesh] unknown primitive `{other}` (grid_square, icosphere, cylinder)"
                    )))
                }
            };
            Ok((mesh, format!("<primitive {name}>")))
        }
        _ => Err(Either::Msg(
            "[mesh] needs exactly one of `path` or `primitive`".into(),
        )),
    }
}
