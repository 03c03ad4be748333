//! The parts of the `impact` command that other crates reuse: the readers of the
//! query files of `impact rays` and `impact inside` (formats in docs/formats-mesh.md),
//! kept here so that they can be fuzzed as the command runs them.
#![warn(missing_docs)]

pub mod query_files;
