//! What several sim integration tests share.

use std::path::PathBuf;

/// Every scene in `fixtures/scenes/`, sorted by path so the tests walk them in one order.
pub fn fixture_scene_paths() -> Vec<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/scenes");
    let mut paths: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    paths.sort();
    paths
}
