//! Contact manifolds for simulation.
