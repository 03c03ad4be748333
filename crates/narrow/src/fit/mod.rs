//! Fitting volumes to point sets, and their tightness.
