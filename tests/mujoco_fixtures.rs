//! Our collision detection against MuJoCo's committed results (docs/mujoco.md): every
//! cross-check scene in `fixtures/xcheck/` is run through `impact_xcheck::detect` and
//! compared with `fixtures/mujoco/<scene>.result.json` (written by mujoco-core 4.0.1
//! through `tests/mujoco/xcheck.py run`) under the rules of `tests/mujoco/README.md`:
//! equal touching pair sets outside the tolerance band (MuJoCo's signed distances of
//! near-touching pairs are in the committed file), deepest penetrations within tolerance,
//! contact counts equal wherever MuJoCo has a rule. Count differences elsewhere are
//! printed as a histogram by pair type.

use impact_xcheck::{compare, detect, Tolerances, XcheckResult, XcheckScene};
use std::path::Path;

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn check(name: &str) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scene_path = root.join("fixtures/xcheck").join(format!("{name}.json"));
    let reference_path = root
        .join("fixtures/mujoco")
        .join(format!("{name}.result.json"));
    let scene = XcheckScene::from_json(&read(&scene_path)).expect("a valid scene");
    let reference = XcheckResult::from_json(&read(&reference_path)).expect("a valid result");
    assert_eq!(reference.engine.as_deref(), Some("mujoco 4.0.1"));
    // The committed near lists must cover the widest band of any pair.
    assert!(
        reference.near_cutoff.is_some_and(|c| c >= 1e-4),
        "near list too narrow"
    );
    let ours = detect(&scene).expect("the scene converts to our shapes");
    let comparison = compare(&scene, &ours, &reference, &Tolerances::default());
    println!("{name}: {}", comparison.report());
    assert!(
        comparison.common_pairs > 0,
        "{name}: no touching pair in common"
    );
    assert!(
        comparison.passed(),
        "{name}: {} hard differences from MuJoCo:\n{}",
        comparison.failures.len(),
        comparison.report()
    );
}

#[test]
fn sphere_rain_matches_mujoco() {
    check("sphere_rain");
}

#[test]
fn boxes_spread_on_a_plane_match_mujoco() {
    check("boxes_spread");
}

#[test]
fn boxes_piled_match_mujoco() {
    check("boxes_piled");
}

#[test]
fn mixed_shapes_with_capsules_and_kdops_match_mujoco() {
    check("mixed");
}

#[test]
fn thousand_bodies_hundred_frames_match_mujoco() {
    check("large_1000");
}

#[test]
fn mixed_bodies_on_a_heightfield_match_mujoco() {
    check("hfield_mixed");
}

#[test]
fn compound_bodies_piled_match_mujoco() {
    check("compounds_piled");
}
