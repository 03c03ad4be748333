//! 10⁴ bodies spawned at one point: every pair of them is a candidate (5·10⁷ pairs), and
//! a manifold for each would take some 15 GB. The narrow phase keeps the first
//! `pair_limit` of them, reports the rest, and memory stays bounded; the kept contacts
//! push the pile apart. (Its own test binary: the peak memory read from /proc is this
//! test's alone.)

use impact_sim::pipeline::pair_limit;
use impact_sim::scene::Scene;
use impact_sim::World;

/// Peak resident memory of this process, bytes (`VmHWM`), where /proc has it.
fn peak_rss() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

#[test]
fn ten_thousand_bodies_spawned_at_one_point_stay_within_the_pair_limit() {
    let scene = Scene::from_ron_str(
        r#"Scene(name: "one point", dt: 0.016666668, steps: 1, broad_phase: BruteForce,
        effects: [Gravity(0.0, -9.81, 0.0), Contact()],
        generators: [Rain(body: Body(shape: Sphere(radius: 0.5)), count: 10000,
            min: (0.0, 5.0, 0.0), max: (0.0, 5.0, 0.0), seed: 1)])"#,
        "one point",
    )
    .unwrap();
    let mut world = World::from_scene(&scene).unwrap();
    let n = world.body_count();
    assert_eq!(n, 10_000);
    let report = *world.step().unwrap();
    let all = n * (n - 1) / 2;
    assert_eq!(report.candidate_pairs, all);
    assert_eq!(report.pairs_over_limit, all - pair_limit(n));
    assert_eq!(world.contacts().count(), pair_limit(n));
    if let Err(state) = world.checked_state_hash() {
        panic!("{state}");
    }
    // The kept contacts push apart the bodies they hold: some have moved off the point.
    let moved = world
        .bodies()
        .filter(|(_, b)| (b.pose().translation - glam::Vec3::new(0.0, 5.0, 0.0)).length() > 0.01)
        .count();
    assert!(moved > 100, "{moved} bodies moved off the point");
    // The broad phase's 5·10⁷ pairs (8 bytes each) and the kept manifolds; without the
    // limit the manifolds alone would take over 10 GB.
    if let Some(peak) = peak_rss() {
        assert!(peak < 2 << 30, "peak resident memory {} MB", peak >> 20);
    }
}
