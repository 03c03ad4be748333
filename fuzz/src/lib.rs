//! Fuzz targets: one function per input path, each taking arbitrary bytes.
//!
//! The file readers get the bytes as the file's contents; the narrow-phase targets read
//! them as f32 bit patterns (and a few selector bytes) handed to the public
//! constructors. Every target checks, besides "no panic": errors are typed values, never
//! aborts; and for the queries the properties of docs/reliability.md (finite results on
//! valid input, a symmetric overlap verdict). A violated property panics, which the
//! fuzzer reports as a crash.
//!
//! `scripts/fuzz.sh SECONDS` runs each target under libFuzzer (coverage-guided, on the
//! stable toolchain); `cargo test -p impact-fuzz` replays the committed inputs under
//! `fixtures/fuzz/<target>/` and runs each target briefly on seeded mutations of them.
#![warn(missing_docs)]

mod files;
mod input;
mod queries;

pub use files::{
    obj_mesh, points_file, rays_file, recording, scene_ron, xcheck_result, xcheck_scene,
};
pub use input::Input;
pub use queries::{contact, toi, volumes};

/// A fuzz target: runs one input, panicking if it breaks a property.
pub type Target = fn(&[u8]);

/// Every target by name (its `fixtures/fuzz/` folder and its libFuzzer binary).
pub const TARGETS: [(&str, Target); 10] = [
    ("scene_ron", scene_ron),
    ("recording", recording),
    ("xcheck_scene", xcheck_scene),
    ("xcheck_result", xcheck_result),
    ("obj_mesh", obj_mesh),
    ("rays_file", rays_file),
    ("points_file", points_file),
    ("volumes", volumes),
    ("contact", contact),
    ("toi", toi),
];
