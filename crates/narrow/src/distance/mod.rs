//! Distances and closest points used by the overlap and contact queries.

mod segment;
mod segment_box;

#[allow(unused_imports)]
pub(crate) use segment::clamp01;
pub use segment::{
    closest_point_on_segment, closest_points_segments, segment_segment_distance_squared,
};
pub(crate) use segment_box::segment_box_closest;
pub use segment_box::segment_box_distance_squared;
