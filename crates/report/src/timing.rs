//! A small timing harness: calls calibrated into batches, the median batch kept.

use std::hint::black_box;
use std::time::{Duration, Instant};

/// Batches per measurement: the median of an odd count.
const BATCHES: usize = 7;

/// Median over batches of the wall time of one call of `f`, in ns. The calls per batch
/// are chosen so that a batch takes about `budget / BATCHES` (at least one call), so one
/// measurement takes about `budget`, or `BATCHES` calls when a call is slower than that.
pub(crate) fn ns_per_call<T>(budget: Duration, mut f: impl FnMut() -> T) -> f64 {
    let per_batch = (budget / BATCHES as u32).max(Duration::from_micros(20));
    // Calibrate (also the warm-up): grow the repetition count until a batch is long enough.
    let mut reps: u64 = 1;
    loop {
        let t = Instant::now();
        for _ in 0..reps {
            black_box(f());
        }
        let e = t.elapsed();
        if e >= per_batch / 2 || reps >= 1 << 30 {
            let scale = per_batch.as_secs_f64() / e.as_secs_f64().max(1e-9);
            reps = ((reps as f64 * scale).round() as u64).clamp(1, 1 << 30);
            break;
        }
        reps *= 4;
    }
    let mut batches: Vec<f64> = (0..BATCHES)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..reps {
                black_box(f());
            }
            t.elapsed().as_secs_f64() * 1e9 / reps as f64
        })
        .collect();
    median(&mut batches)
}

/// The median of `v`, which it sorts in place (by `total_cmp`): the upper of the two
/// middle values for an even count, so the result is always one of the measurements;
/// NaN for an empty slice.
///
/// ```
/// use impact_report::median;
/// assert_eq!(median(&mut [3.0, 1.0, 2.0]), 2.0);
/// assert_eq!(median(&mut [4.0, 1.0, 3.0, 2.0]), 3.0);
/// ```
pub fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_of_odd_and_even() {
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&mut [4.0, 1.0, 3.0, 2.0]), 3.0);
        assert!(median(&mut []).is_nan());
    }
}
