//! The pipeline stages, one function each, called from `World::step` only.

mod broad_phase;
mod continuous;
mod integrate;
mod narrow_phase;
pub(crate) mod sleep;

pub(crate) use broad_phase::{broad_phase, refresh_boxes};
pub(crate) use continuous::continuous;
pub(crate) use integrate::{
    gather_states, integrate_positions, integrate_velocities, scatter_states,
};
pub(crate) use narrow_phase::narrow_phase;
