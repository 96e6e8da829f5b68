//! The one error type of mesh intake, validation, topology and remeshing.
//!
//! Every variant names the file (or `<mesh>` for an in-memory mesh), the problem and
//! where it was found (line, byte offset, face or vertex index, loop count), so a
//! user can open the file and look.

/// The name used for a mesh that was built in memory rather than read from a file.
pub const IN_MEMORY: &str = "<mesh>";

/// A mesh was rejected or could not be read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MeshError {
    /// The file could not be opened or read.
    #[error("{file}: cannot read: {source}")]
    Io {
        /// File name.
        file: String,
        /// The operating system's reason.
        #[source]
        source: std::io::Error,
    },
    /// The path names a directory or another non-regular file.
    #[error("{file}: not a regular file")]
    NotAFile {
        /// File name.
        file: String,
    },
    /// The extension names no supported format.
    #[error("{file}: unknown mesh format {ext:?} (expected .obj, .stl, .ply or .off)")]
    UnknownFormat {
        /// File name.
        file: String,
        /// The extension found (may be empty).
        ext: String,
    },
    /// The file holds no triangles at all.
    #[error("{file}: no triangles in the file")]
    Empty {
        /// File name.
        file: String,
    },
    /// The file's contents do not follow its format.
    #[error("{file}: {at}: {message}")]
    Parse {
        /// File name.
        file: String,
        /// Where: `line N`, `byte N`, `header`, …
        at: String,
        /// What is wrong there.
        message: String,
    },
    /// A binary file ends before the data its header announces.
    #[error("{file}: truncated: header announces {expected} bytes, file has {found}")]
    Truncated {
        /// File name.
        file: String,
        /// Bytes the header implies.
        expected: u64,
        /// Bytes present.
        found: u64,
    },
    /// A header announces more elements than the reader accepts.
    #[error("{file}: header announces {count} {what}, more than the limit of {limit}")]
    TooLarge {
        /// File name.
        file: String,
        /// Element kind (`triangles`, `vertices`, …).
        what: &'static str,
        /// Count the header claims.
        count: u64,
        /// Largest count accepted.
        limit: u64,
    },
    /// A vertex coordinate is NaN or infinite.
    #[error("{file}: vertex {vertex} has a non-finite coordinate")]
    NonFinite {
        /// File name.
        file: String,
        /// Vertex index (0-based, as stored in the file).
        vertex: usize,
    },
    /// A face refers to a vertex that does not exist.
    #[error("{file}: face {face} refers to vertex {index}, but there are only {vertices}")]
    BadIndex {
        /// File name.
        file: String,
        /// Face index (0-based).
        face: usize,
        /// The offending vertex index.
        index: i64,
        /// Number of vertices.
        vertices: usize,
    },
    /// Every face was degenerate (zero area) and dropped.
    #[error("{file}: all {faces} faces have zero area")]
    Degenerate {
        /// File name.
        file: String,
        /// Faces read.
        faces: usize,
    },
    /// An edge is shared by more than two faces.
    #[error("{file}: non-manifold edge between vertices {a} and {b}: shared by {faces} faces")]
    NonManifoldEdge {
        /// File name.
        file: String,
        /// First vertex of the edge.
        a: usize,
        /// Second vertex of the edge.
        b: usize,
        /// Number of faces on the edge.
        faces: usize,
    },
    /// The faces around a vertex form more than one fan (a pinch point).
    #[error("{file}: non-manifold vertex {vertex}: its faces form {fans} separate fans")]
    NonManifoldVertex {
        /// File name.
        file: String,
        /// The vertex.
        vertex: usize,
        /// Number of fans meeting at it.
        fans: usize,
    },
    /// Two faces traverse a shared edge in the same direction (orientation flips there).
    #[error("{file}: faces {face} and {other} disagree on orientation across the edge {a}–{b}")]
    Orientation {
        /// File name.
        file: String,
        /// One face.
        face: usize,
        /// The other face.
        other: usize,
        /// First vertex of the shared edge.
        a: usize,
        /// Second vertex of the shared edge.
        b: usize,
    },
    /// The surface cannot be oriented at all (a Möbius-like component).
    #[error("{file}: the surface is not orientable (contradiction at face {face})")]
    NonOrientable {
        /// File name.
        file: String,
        /// Face where the contradiction closed.
        face: usize,
    },
    /// The surface has holes and `--open-top` was not given.
    #[error(
        "{file}: the surface is open: {loops} boundary loop(s) ({edges} boundary edges); \
         pass --open-top to use them as the pour opening"
    )]
    Open {
        /// File name.
        file: String,
        /// Number of boundary loops.
        loops: usize,
        /// Number of boundary edges.
        edges: usize,
    },
    /// The surface consists of several disconnected pieces.
    #[error("{file}: {count} disconnected components (face counts {sizes:?}); expected one")]
    Components {
        /// File name.
        file: String,
        /// Number of components.
        count: usize,
        /// Faces per component, largest first (at most 8 listed).
        sizes: Vec<usize>,
    },
    /// An option is out of range (a size ≤ 0, a resolution < 4, …).
    #[error("{file}: invalid option {option}: {message}")]
    Option {
        /// File name.
        file: String,
        /// The option (`--size`, `--resolution`, …).
        option: &'static str,
        /// Why it is invalid.
        message: String,
    },
    /// The remesher could not produce a valid working mesh.
    #[error("{file}: remeshing failed: {message}")]
    Remesh {
        /// File name.
        file: String,
        /// What went wrong.
        message: String,
    },
}

/// The `file` field every variant holds, by reference or mutably as `$error` is
/// borrowed: one list of the variants for both accessors.
macro_rules! file_of {
    ($error:expr) => {
        match $error {
            MeshError::Io { file, .. }
            | MeshError::NotAFile { file }
            | MeshError::UnknownFormat { file, .. }
            | MeshError::Empty { file }
            | MeshError::Parse { file, .. }
            | MeshError::Truncated { file, .. }
            | MeshError::TooLarge { file, .. }
            | MeshError::NonFinite { file, .. }
            | MeshError::BadIndex { file, .. }
            | MeshError::Degenerate { file, .. }
            | MeshError::NonManifoldEdge { file, .. }
            | MeshError::NonManifoldVertex { file, .. }
            | MeshError::Orientation { file, .. }
            | MeshError::NonOrientable { file, .. }
            | MeshError::Open { file, .. }
            | MeshError::Components { file, .. }
            | MeshError::Option { file, .. }
            | MeshError::Remesh { file, .. } => file,
        }
    };
}

impl MeshError {
    /// The same error attributed to `file` (replaces the file name the variant holds).
    pub fn in_file(mut self, name: &str) -> Self {
        *self.file_mut() = name.to_string();
        self
    }

    /// The file name this error names.
    pub fn file(&self) -> &str {
        file_of!(self)
    }

    fn file_mut(&mut self) -> &mut String {
        file_of!(self)
    }

    /// True when the input itself was rejected (as opposed to an I/O failure):
    /// the CLI maps these to exit code 3.
    pub fn is_invalid_input(&self) -> bool {
        !matches!(self, Self::Io { .. })
    }
}
