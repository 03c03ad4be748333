//! Distances and closest points used by the overlap and contact queries.

mod segment;

#[allow(unused_imports)]
pub(crate) use segment::clamp01;
pub use segment::{
    closest_point_on_segment, closest_points_segments, segment_segment_distance_squared,
};
