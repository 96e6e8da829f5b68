//! The intake flags every mesh-reading subcommand shares; flatten them in with
//! `#[command(flatten)] intake: IntakeArgs`.

use super::exit::Failure;
use formwork::mesh::default_model;
use formwork::mesh::intake::{self, LoadOptions, Loaded, RawMesh, Units};
use formwork::mesh::{remesh, RemeshOptions, Remeshed};
use std::path::PathBuf;

/// Name under which the built-in model appears in reports and errors.
pub const DEFAULT_MODEL_NAME: &str = "bean (built-in default model)";

/// Which mesh to read and how to interpret it.
#[derive(Clone, Debug, clap::Args)]
pub struct IntakeArgs {
    /// Mesh file: .obj, .stl (ASCII or binary), .ply (ASCII or binary) or .off.
    /// Without it, the built-in default model (a 0.4 m bean-shaped vase) is used.
    #[arg(value_name = "MODEL")]
    pub model: Option<PathBuf>,
    /// Unit of the file's coordinates: mm, cm or m.
    #[arg(long, value_name = "UNIT", default_value = "m", value_parser = parse_units)]
    pub units: Units,
    /// Scale uniformly so that the longest bounding-box side is M metres
    /// (applied after --units).
    #[arg(long, value_name = "M")]
    pub size: Option<f64>,
    /// Accept an open surface: its boundary loops become the pour opening(s).
    /// Without it an open mesh is refused.
    #[arg(long)]
    pub open_top: bool,
    /// Working resolution: remesh to about N vertices (default 3000).
    #[arg(long, value_name = "N", conflicts_with = "edge")]
    pub resolution: Option<usize>,
    /// Working resolution as a target edge length in metres (instead of --resolution).
    #[arg(long, value_name = "M")]
    pub edge: Option<f64>,
}

fn parse_units(s: &str) -> Result<Units, String> {
    s.parse()
}

impl IntakeArgs {
    /// The library's options for these flags.
    pub fn load_options(&self) -> LoadOptions {
        LoadOptions {
            units: self.units,
            size: self.size,
            open_top: self.open_top,
        }
    }

    /// The remesher's options for these flags.
    pub fn remesh_options(&self) -> RemeshOptions {
        RemeshOptions {
            target_vertices: self.resolution,
            target_edge: self.edge,
            ..RemeshOptions::default()
        }
    }

    /// The working mesh of `loaded` at the requested resolution.
    pub fn working(&self, loaded: &Loaded) -> Result<Remeshed, Failure> {
        let spin = super::progress::spinner("remeshing");
        let r = remesh(&loaded.mesh, &self.remesh_options()).map_err(|e| e.in_file(&loaded.file));
        spin.finish_and_clear();
        let r = r?;
        tracing::info!(
            vertices = r.mesh.positions.len(),
            target_edge_m = r.target_edge,
            hausdorff_m = r.hausdorff,
            "working mesh"
        );
        Ok(r)
    }

    /// Read and validate the model (or build the default one).
    pub fn load(&self) -> Result<Loaded, Failure> {
        let opts = self.load_options();
        let spin = super::progress::spinner("loading");
        let loaded = match &self.model {
            Some(path) => intake::load(path, &opts)?,
            None => {
                // The built-in model is in metres whatever --units says.
                let bean = default_model::bean();
                let raw = RawMesh {
                    positions: bean.positions.iter().map(|p| p.coords.into()).collect(),
                    faces: bean.faces,
                };
                let opts = LoadOptions {
                    units: Units::M,
                    ..opts
                };
                let mut l = intake::from_raw(raw, DEFAULT_MODEL_NAME, &opts)?;
                l.report.format = "built-in".to_string();
                l
            }
        };
        spin.finish_and_clear();
        tracing::info!(
            file = %loaded.file,
            vertices = loaded.mesh.positions.len(),
            faces = loaded.mesh.faces.len(),
            "loaded"
        );
        Ok(loaded)
    }
}
