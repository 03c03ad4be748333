//! `shapes_overlap` agrees with the exact distance on seeded random pairs of every kind.

use impact_narrow::distance::shape_distance;
use impact_narrow::overlap::shapes_overlap;
use impact_testkit::shapes::{random_shape, PAIRS};
use impact_testkit::Rng;

#[test]
fn shapes_overlap_agrees_with_distance_on_every_pair() {
    let mut rng = Rng::new(17);
    for (ka, kb) in PAIRS {
        let (mut yes, mut no, mut missed) = (0, 0, 0);
        for _ in 0..2000 {
            let (a, ra) = random_shape(&mut rng, ka);
            let (b, rb) = random_shape(&mut rng, kb);
            let (pa, pb) = (rng.pose(1.0), rng.pose(2.0));
            let got = shapes_overlap(&a, &pa, &b, &pb);
            let d = shape_distance(&a, &pa, &b, &pb).unwrap();
            // Near contact the volume tests and GJK may round either way.
            let tolerance = 1e-4 * (ra + rb);
            if d.distance > tolerance {
                assert!(
                    !got,
                    "{ka:?}-{kb:?}: {a:?} at {pa:?}, {b:?} at {pb:?}: {d:?}"
                );
                no += 1;
            } else if d.distance <= 0.0 {
                yes += got as u32;
                // GJK reports 0 within its tolerance of touching: only grazing pairs
                // may come out apart.
                missed += !got as u32;
            }
        }
        assert!(
            yes > 100 && no > 100,
            "{ka:?}-{kb:?}: {yes} overlapping, {no} apart"
        );
        assert!(
            missed * 100 <= yes,
            "{ka:?}-{kb:?}: {missed} of {yes} overlaps missed"
        );
    }
}
