//! # impact-accel
//!
//! Object hierarchies over complex geometry: a bounding volume alone does not reduce the
//! cost of a query against a mesh of n triangles; a hierarchy of them brings it from O(n)
//! to about O(log n).
//!
//! * [`TriMesh`]: validated indexed triangles ([`Degenerate`] says what happens to
//!   zero-area ones), [`load_obj`] through `tobj`, [`generate`]d test meshes, and the
//!   [watertight](TriMesh::is_watertight) check;
//! * [`Bvh<V>`]: a binary hierarchy whose volume kind is a type parameter (AABB, sphere,
//!   OBB, capsule, k-DOP 6/14/18/26), median or binned-SAH build, [refit](Bvh::refit);
//! * queries, each equal to [`Brute`] force: first / any / all ray hits with the
//!   [watertight ray–triangle test](triangle), [point membership](membership), triangles
//!   overlapping a volume, overlapping triangle pairs of two meshes and their closest
//!   distance;
//! * space partitions answering the same queries: a regular [`Grid`] (3D-DDA, mailboxed),
//!   an adaptive [`Octree`] (plain or loose), a SAH [`KdTree`] and a [`BspTree`] of
//!   balanced cells classified in or out, so that membership is a descent;
//! * [`MeshQuery`] and [`build_structure`]: every structure behind one interface, by name;
//! * complex shapes for contacts: [`HeightField`], [`Compound`] (with exact
//!   [mass properties](Compound::mass_properties)) and the [`contact`] module (primitives
//!   against meshes and heightfields with internal-edge handling, compounds against
//!   everything);
//! * [multiple bounding volumes](fit_union): a point set split by PCA into 2–3 parts,
//!   each fitted on its own.
//!
//! ```
//! use impact_accel::{generate, Brute, BuildOptions, Bvh};
//! use impact_narrow::{Kdop14, Ray};
//! use glam::Vec3;
//! let torus = generate::torus(1.0, 0.4, 48, 24).unwrap();
//! assert!(torus.is_watertight());
//! let bvh = Bvh::<Kdop14>::build(&torus, BuildOptions::default()).unwrap();
//! let ray = Ray::new(Vec3::new(-3.0, 0.1, 0.05), Vec3::X);
//! assert_eq!(bvh.ray_first(&ray, f32::INFINITY), Brute::new(&torus).ray_first(&ray, f32::INFINITY));
//! assert!(bvh.contains_point(Vec3::new(1.0, 0.0, 0.0)) && !bvh.contains_point(Vec3::ZERO));
//! ```
#![warn(missing_docs)]

mod brute;
mod bsp;
mod build;
mod bv;
mod bvh;
mod clip;
pub mod closest;
mod compound;
pub mod contact;
mod error;
pub mod generate;
mod grid;
mod heightfield;
mod kdtree;
mod mailbox;
pub mod membership;
mod mesh;
mod obj;
mod octree;
mod query;
mod space;
mod split;
pub mod triangle;
mod wide;

pub use brute::Brute;
pub use bsp::{BspOptions, BspTree, Fragment};
pub use build::{BuildOptions, Split};
pub use bv::BoundingVolume;
pub use bvh::{Bvh, MeshHit, TraversalStats};
pub use compound::{Compound, CompoundError, MassProperties};
pub use error::MeshError;
pub use grid::{Grid, GridOptions};
pub use heightfield::{HeightField, HeightFieldError};
pub use kdtree::{KdOptions, KdTree};
pub use mesh::{is_degenerate, triangle_normal, Degenerate, TriMesh, MAX_TRIANGLES};
pub use obj::{load_obj, parse_obj, ObjObjects};
pub use octree::{Octree, OctreeOptions};
pub use query::{build_structure, structure_name, MeshQuery, STRUCTURES};
pub use split::{fit_union, split_points, MIN_PART_POINTS};
