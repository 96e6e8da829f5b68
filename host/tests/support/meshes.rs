//! Where the integration tests find ../shared/meshes (one rule for every test file).

use std::path::PathBuf;

/// The test-mesh folder: `$FORMWORK_MESHES`, else `../shared/meshes` beside the
/// workspace. Missing: a visible SKIP (None), or a failure when `CI=true`.
pub fn meshes() -> Option<PathBuf> {
    let dir = std::env::var_os("FORMWORK_MESHES")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../shared/meshes"))
        });
    if dir.is_dir() {
        return Some(dir);
    }
    assert!(
        std::env::var("CI").as_deref() != Ok("true"),
        "test meshes not found at {} (set FORMWORK_MESHES)",
        dir.display()
    );
    eprintln!("SKIP: test meshes not found at {}", dir.display());
    None
}
