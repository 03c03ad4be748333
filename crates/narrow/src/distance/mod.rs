//! Distances and closest points used by the overlap and contact queries, and between
//! placed shapes ([`shape_distance`]).

mod gjk;
mod segment;
mod segment_box;
mod shape;
pub(crate) mod support;

pub(crate) use gjk::{gjk_cast, CastEnd};
pub use gjk::{GJK_MAX_ITERATIONS, GJK_TOLERANCE};
#[allow(unused_imports)]
pub(crate) use segment::clamp01;
pub use segment::{
    closest_point_on_segment, closest_points_segments, segment_segment_distance_squared,
};
pub(crate) use segment_box::segment_box_closest;
pub use segment_box::segment_box_distance_squared;
pub(crate) use shape::{local_core_distance, uses_gjk, CoreDistance};
pub use shape::{shape_distance, ShapeDistance};
