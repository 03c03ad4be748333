//! The `xcheck-result/1` document: touching pairs per frame, with contact counts and
//! deepest signed distances.

use crate::XcheckError;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The format tag of a result document.
pub const RESULT_FORMAT: &str = "xcheck-result/1";

/// The index the ground takes in a pair.
pub const GROUND: i64 = -1;

/// The index the heightfield takes in a pair (scenes with a heightfield only).
pub const HFIELD: i64 = -2;

/// Touching pairs per frame, as one engine saw them.
///
/// ```
/// use impact_xcheck::{XcheckResult, TouchingPair};
/// let text = r#"{"format": "xcheck-result/1",
///   "frames": [{"ncon": 5, "pairs": [[-1, 0, 4, -0.001], [0, 3, 1, -2e-5]]}]}"#;
/// let result = XcheckResult::from_json(text).unwrap();
/// assert_eq!(result.frames[0].pairs[1], TouchingPair { a: 0, b: 3, contacts: 1, min_dist: -2e-5 });
/// assert_eq!(XcheckResult::from_json(&result.to_json()).unwrap(), result);
/// ```
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct XcheckResult {
    /// Always [`RESULT_FORMAT`].
    pub format: String,
    /// Which engine wrote the result (optional, for people).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub engine: Option<String>,
    /// Every pair whose signed distance lies in `[-near_cutoff, near_cutoff]` is listed in
    /// its frame's [`near`](ResultFrame::near), so a comparison can excuse pairs within a
    /// tolerance band up to this wide without asking the engine again. `None`: the
    /// result carries no near list.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub near_cutoff: Option<f64>,
    /// One entry per scene frame.
    pub frames: Vec<ResultFrame>,
}

/// The touching pairs of one frame.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ResultFrame {
    /// The sum of `contacts` over `pairs`.
    pub ncon: u64,
    /// Touching pairs sorted by `(a, b)`, `a < b`, the ground as [`GROUND`], the
    /// heightfield as [`HFIELD`].
    pub pairs: Vec<TouchingPair>,
    /// Pairs (touching or not) with their signed distance, when it is within the
    /// result's `near_cutoff` of zero; sorted by `(a, b)`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub near: Vec<NearPair>,
    /// The geom pairs of every touching pair with a compound body: `[a, i, b, j, ...]`
    /// for geom `i` of `a` and geom `j` of `b` (0 for a primitive body, the ground and
    /// the heightfield), sorted by `(a, i, b, j)`. Their counts sum to the pair's.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub parts: Vec<PartPair>,
    /// The geom pairs of compound bodies whose signed distance is within the result's
    /// `near_cutoff` of zero, touching or not; sorted by `(a, i, b, j)`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub near_parts: Vec<NearPartPair>,
}

/// `[a, i, b, j, contacts, min_dist]`: geom `i` of `a` touching geom `j` of `b`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(
    from = "(i64, u32, i64, u32, u64, f64)",
    into = "(i64, u32, i64, u32, u64, f64)"
)]
pub struct PartPair {
    /// Lower index, as in [`TouchingPair::a`].
    pub a: i64,
    /// The geom of `a` (0 for a primitive, the ground or the heightfield).
    pub i: u32,
    /// Higher index (a body).
    pub b: i64,
    /// The geom of `b`.
    pub j: u32,
    /// Number of contact points between the two geoms.
    pub contacts: u64,
    /// Signed distance of their deepest point.
    pub min_dist: f64,
}

impl From<(i64, u32, i64, u32, u64, f64)> for PartPair {
    fn from((a, i, b, j, contacts, min_dist): (i64, u32, i64, u32, u64, f64)) -> Self {
        PartPair {
            a,
            i,
            b,
            j,
            contacts,
            min_dist,
        }
    }
}

impl From<PartPair> for (i64, u32, i64, u32, u64, f64) {
    fn from(p: PartPair) -> Self {
        (p.a, p.i, p.b, p.j, p.contacts, p.min_dist)
    }
}

/// `[a, i, b, j, dist]`: two geoms near touching and their signed distance.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(from = "(i64, u32, i64, u32, f64)", into = "(i64, u32, i64, u32, f64)")]
pub struct NearPartPair {
    /// Lower index.
    pub a: i64,
    /// The geom of `a`.
    pub i: u32,
    /// Higher index (a body).
    pub b: i64,
    /// The geom of `b`.
    pub j: u32,
    /// Signed distance between the two geoms.
    pub dist: f64,
}

impl From<(i64, u32, i64, u32, f64)> for NearPartPair {
    fn from((a, i, b, j, dist): (i64, u32, i64, u32, f64)) -> Self {
        NearPartPair { a, i, b, j, dist }
    }
}

impl From<NearPartPair> for (i64, u32, i64, u32, f64) {
    fn from(p: NearPartPair) -> Self {
        (p.a, p.i, p.b, p.j, p.dist)
    }
}

/// `[a, b, contacts, min_dist]`: a touching pair.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(from = "(i64, i64, u64, f64)", into = "(i64, i64, u64, f64)")]
pub struct TouchingPair {
    /// Lower index (the ground is [`GROUND`], the heightfield [`HFIELD`]).
    pub a: i64,
    /// Higher index (a body).
    pub b: i64,
    /// Number of contact points.
    pub contacts: u64,
    /// Signed distance of the deepest point (negative = penetration).
    pub min_dist: f64,
}

impl From<(i64, i64, u64, f64)> for TouchingPair {
    fn from((a, b, contacts, min_dist): (i64, i64, u64, f64)) -> Self {
        TouchingPair {
            a,
            b,
            contacts,
            min_dist,
        }
    }
}

impl From<TouchingPair> for (i64, i64, u64, f64) {
    fn from(p: TouchingPair) -> Self {
        (p.a, p.b, p.contacts, p.min_dist)
    }
}

/// `[a, b, dist]`: a pair near touching and its signed distance.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(from = "(i64, i64, f64)", into = "(i64, i64, f64)")]
pub struct NearPair {
    /// Lower index (the ground is [`GROUND`]).
    pub a: i64,
    /// Higher index.
    pub b: i64,
    /// Signed distance between the two shapes (negative = penetration depth).
    pub dist: f64,
}

impl From<(i64, i64, f64)> for NearPair {
    fn from((a, b, dist): (i64, i64, f64)) -> Self {
        NearPair { a, b, dist }
    }
}

impl From<NearPair> for (i64, i64, f64) {
    fn from(p: NearPair) -> Self {
        (p.a, p.b, p.dist)
    }
}

impl XcheckResult {
    /// Parses and validates a result (see [`validate`](Self::validate)).
    pub fn from_json(text: &str) -> Result<XcheckResult, XcheckError> {
        let result: XcheckResult = serde_json::from_str(text).map_err(XcheckError::Json)?;
        result.validate()?;
        Ok(result)
    }

    /// Compact JSON; every f64 is written with the digits that read back to it exactly.
    pub fn to_json(&self) -> String {
        // Serialising plain data to a String cannot fail.
        serde_json::to_string(self).unwrap_or_default()
    }

    /// Checks the format tag, pair order, `ncon` sums and finite distances.
    pub fn validate(&self) -> Result<(), XcheckError> {
        if self.format != RESULT_FORMAT {
            return Err(XcheckError::Format {
                expected: RESULT_FORMAT,
                found: self.format.clone(),
            });
        }
        for (f, frame) in self.frames.iter().enumerate() {
            let bad = |reason: String| XcheckError::Result { frame: f, reason };
            let sum: u64 = frame.pairs.iter().map(|p| p.contacts).sum();
            if sum != frame.ncon {
                return Err(bad(format!(
                    "ncon {} is not the sum of the pair counts {sum}",
                    frame.ncon
                )));
            }
            let keys = frame.pairs.iter().map(|p| (p.a, p.b));
            let near_keys = frame.near.iter().map(|p| (p.a, p.b));
            for (what, keys) in [
                ("pairs", keys.collect::<Vec<_>>()),
                ("near", near_keys.collect()),
            ] {
                if keys.iter().any(|&(a, b)| a >= b || a < HFIELD || b < 0) {
                    return Err(bad(format!(
                        "{what}: every pair needs -2 <= a < b and b >= 0"
                    )));
                }
                if keys.windows(2).any(|w| w[0] >= w[1]) {
                    return Err(bad(format!("{what}: pairs must be sorted and unique")));
                }
            }
            if frame.pairs.iter().any(|p| !p.min_dist.is_finite())
                || frame.near.iter().any(|p| !p.dist.is_finite())
                || frame.parts.iter().any(|p| !p.min_dist.is_finite())
                || frame.near_parts.iter().any(|p| !p.dist.is_finite())
            {
                return Err(bad("distances must be finite".into()));
            }
            let part_keys = frame.parts.iter().map(|p| (p.a, p.i, p.b, p.j));
            let near_part_keys = frame.near_parts.iter().map(|p| (p.a, p.i, p.b, p.j));
            for (what, keys) in [
                ("parts", part_keys.collect::<Vec<_>>()),
                ("near_parts", near_part_keys.collect()),
            ] {
                if keys
                    .iter()
                    .any(|&(a, _, b, _)| a >= b || a < HFIELD || b < 0)
                {
                    return Err(bad(format!(
                        "{what}: every pair needs -2 <= a < b and b >= 0"
                    )));
                }
                if keys.windows(2).any(|w| w[0] >= w[1]) {
                    return Err(bad(format!("{what}: pairs must be sorted and unique")));
                }
            }
            // Each pair's parts add up to it.
            let mut sums: BTreeMap<(i64, i64), u64> = BTreeMap::new();
            for p in &frame.parts {
                let sum = sums.entry((p.a, p.b)).or_default();
                *sum = sum.saturating_add(p.contacts);
            }
            for ((a, b), sum) in sums {
                let pair = frame.pairs.iter().find(|p| (p.a, p.b) == (a, b));
                if pair.map(|p| p.contacts) != Some(sum) {
                    return Err(bad(format!(
                        "parts of ({a}, {b}) have {sum} contacts, not those of a touching pair"
                    )));
                }
            }
        }
        Ok(())
    }
}
