//! The pipeline stages, one function each, called from `World::step` only.

mod broad_phase;
mod continuous;
mod integrate;
mod narrow_phase;
pub(crate) mod sleep;

pub(crate) use broad_phase::{broad_phase, refresh_boxes};
pub(crate) use continuous::continuous;
pub(crate) use integrate::{
    first_non_finite, gather_states, integrate_positions, integrate_velocities, scatter_kinematic,
    scatter_states,
};
pub(crate) use narrow_phase::{contact_events, narrow_phase, NarrowOut, Scratch};
