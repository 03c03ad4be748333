//! Transitional shim over `impact_rng`, kept only until the test helpers move to
//! `impact-testkit`.
#![doc(hidden)]

/// Advances `state` and returns the next 64 bits of the SplitMix64 stream.
#[inline]
pub fn split_mix64(state: &mut u64) -> u64 {
    let mut r = impact_rng::SplitMix64::new(*state);
    let z = r.next_u64();
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z
}
