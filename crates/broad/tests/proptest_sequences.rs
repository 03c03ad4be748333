//! Proptest-driven operation sequences: every phase equals `BruteForce` after each frame.

use glam::Vec3;
use impact_broad::{BroadPhase, BruteForce, DynamicBvh, SweepAndPrune, UniformGrid};
use impact_narrow::Aabb;
use proptest::prelude::*;

#[derive(Clone, Debug)]
enum Op {
    Insert(u32, Aabb),
    Update(u32, Aabb),
    Remove(u32),
    Frame,
}

fn aabb() -> impl Strategy<Value = Aabb> {
    // Integer-ish coordinates: many exact ties; sizes from 0 (points) to 1e4.
    (
        prop::array::uniform3(-40i32..40),
        prop::array::uniform3(0u32..6),
        prop_oneof![Just(1.0f32), Just(0.25), Just(100.0), Just(1.0e4)],
    )
        .prop_map(|(c, h, scale)| {
            let c = Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32);
            let h = Vec3::new(h[0] as f32, h[1] as f32, h[2] as f32) * 0.5 * scale;
            Aabb {
                min: c - h,
                max: c + h,
            }
        })
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        3 => (0u32..24, aabb()).prop_map(|(i, b)| Op::Insert(i, b)),
        4 => (0u32..24, aabb()).prop_map(|(i, b)| Op::Update(i, b)),
        1 => (0u32..24).prop_map(Op::Remove),
        2 => Just(Op::Frame),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]
    #[test]
    fn random_sequences_match_brute_force(ops in prop::collection::vec(op(), 1..120)) {
        let mut oracle = BruteForce::new();
        let mut phases: Vec<Box<dyn BroadPhase>> = vec![
            Box::new(SweepAndPrune::new()),
            Box::new(UniformGrid::new()),
            Box::new(UniformGrid::with_cell_size(3.0)),
            Box::new(DynamicBvh::new(0.5)),
        ];
        let (mut want, mut got) = (Vec::new(), Vec::new());
        for op in ops.iter().chain(std::iter::once(&Op::Frame)) {
            for p in std::iter::once(&mut oracle as &mut dyn BroadPhase)
                .chain(phases.iter_mut().map(|p| p.as_mut()))
            {
                match op {
                    Op::Insert(i, b) => p.insert(*i, *b),
                    Op::Update(i, b) => p.update(*i, *b),
                    Op::Remove(i) => p.remove(*i),
                    Op::Frame => {}
                }
            }
            if matches!(op, Op::Frame) {
                oracle.pairs(&mut want);
                for (k, p) in phases.iter_mut().enumerate() {
                    p.pairs(&mut got);
                    prop_assert_eq!(&got, &want, "phase {}", k);
                }
            }
        }
    }
}
