//! The world and its pipeline: free fall against the closed form, which stages run for
//! which effects, zero-valued effects changing no bit, determinism, quaternion drift,
//! and adding, removing and moving bodies between steps with contact events.

use glam::{Quat, Vec3};
use impact_narrow::Pose;
use impact_sim::pipeline::Stage;
use impact_sim::scene::{BodyDesc, BodyError, BodyKind, MassDesc, Scene, ShapeDesc};
use impact_sim::{BodyId, ContactEventKind, World};

fn world(text: &str) -> World {
    World::from_scene(&Scene::from_ron_str(text, "test").unwrap()).unwrap()
}

fn run(world: &mut World, steps: usize) {
    for _ in 0..steps {
        world.step();
    }
}

#[test]
fn free_fall_matches_the_closed_form_for_several_dt() {
    let g = -9.81f32;
    let mut errors = Vec::new();
    for (dt, substeps) in [
        (1.0f32 / 30.0, 1u32),
        (1.0 / 60.0, 1),
        (1.0 / 60.0, 4),
        (1.0 / 240.0, 2),
    ] {
        let mut w = world(&format!(
            "Scene(dt: {dt}, substeps: {substeps}, steps: 1, broad_phase: BruteForce,
               effects: [Gravity(0.0, {g}, 0.0)],
               bodies: [Body(shape: Sphere(radius: 0.5), position: (0.0, 100.0, 0.0), velocity: (1.0, 2.0, 0.0))])"
        ));
        let steps = (2.0 / dt).round() as usize;
        run(&mut w, steps);
        let t = steps as f64 * dt as f64;
        let h = dt as f64 / substeps as f64;
        let body = w.body(BodyId(0)).unwrap();
        let (p, v) = (body.pose().translation, body.velocity());
        let closed_y = 100.0 + 2.0 * t + 0.5 * g as f64 * t * t;
        let closed_vy = 2.0 + g as f64 * t;
        // Symplectic Euler leads the parabola by exactly g h t / 2.
        let bound = 0.5 * (g as f64).abs() * h * t;
        let err = (p.y as f64 - closed_y).abs();
        assert!(err <= bound * 1.01 + 1e-3, "dt {dt}: error {err} > {bound}");
        assert!(
            err >= bound * 0.9 - 1e-3,
            "dt {dt}: error {err} should be about {bound}"
        );
        assert!((v.y as f64 - closed_vy).abs() < 1e-3, "dt {dt}: vy {}", v.y);
        assert!((p.x as f64 - (1.0 * t)).abs() < 1e-3, "x moves uniformly");
        errors.push((h, err));
    }
    // Smaller substep, smaller error.
    errors.sort_by(|a, b| a.0.total_cmp(&b.0));
    assert!(
        errors.windows(2).all(|w| w[0].1 <= w[1].1 + 1e-4),
        "{errors:?}"
    );
}

const SPHERES_ON_PLANE: &str = "bodies: [Body(shape: Plane(normal: (0.0, 1.0, 0.0), offset: 0.0), kind: Static)],
    generators: [Rain(body: Body(shape: Sphere(radius: 0.25), velocity: (0.5, 0.0, -0.25)), count: 60, min: (-2.0, 0.3, -2.0), max: (2.0, 6.0, 2.0), seed: 3)]";

#[test]
fn detection_only_scene_runs_no_solver_and_no_gravity_stage() {
    let mut w = world(&format!(
        "Scene(dt: 0.016666668, steps: 1, broad_phase: BruteForce, {SPHERES_ON_PLANE})"
    ));
    let report = *w.step();
    assert!(report.ran(Stage::BroadPhase) && report.ran(Stage::NarrowPhase));
    assert!(
        report.ran(Stage::IntegratePositions),
        "dynamic bodies move with their velocity"
    );
    for stage in [
        Stage::SolveContacts,
        Stage::IntegrateVelocities,
        Stage::Sleep,
    ] {
        assert!(!report.ran(stage), "{stage:?} ran");
        assert!(!w.pipeline().has(stage));
        assert_eq!(report.time(stage), std::time::Duration::ZERO);
    }
    assert!(report.candidate_pairs > 0);
    // Velocities are untouched by detection.
    for (_, b) in w.bodies().filter(|(_, b)| b.kind() == BodyKind::Dynamic) {
        assert_eq!(b.velocity(), Vec3::new(0.5, 0.0, -0.25));
    }
}

#[test]
fn static_detection_scene_runs_only_the_broad_and_narrow_phases() {
    let scene = Scene::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fixtures/scenes/detection_static.ron"
    ))
    .unwrap();
    let mut w = World::from_scene(&scene).unwrap();
    let report = *w.step();
    let ran: Vec<Stage> = Stage::ALL.into_iter().filter(|&s| report.ran(s)).collect();
    assert_eq!(ran, vec![Stage::BroadPhase, Stage::NarrowPhase]);
    assert_eq!(report.bodies, 8000);
}

#[test]
fn contact_without_gravity_has_a_solver_but_no_velocity_stage() {
    let mut w = world(&format!(
        "Scene(dt: 0.016666668, steps: 1, broad_phase: BruteForce, effects: [Contact()], {SPHERES_ON_PLANE})"
    ));
    let report = *w.step();
    assert!(report.ran(Stage::SolveContacts));
    assert!(!report.ran(Stage::IntegrateVelocities));
}

fn final_hash(effects: &str, steps: usize) -> u64 {
    let mut w = world(&format!(
        "Scene(dt: 0.016666668, substeps: 4, steps: 1, broad_phase: BruteForce, effects: [{effects}], {SPHERES_ON_PLANE})"
    ));
    run(&mut w, steps);
    w.state_hash()
}

#[test]
fn removing_an_effect_whose_parameter_is_zero_changes_no_bit() {
    let base = "Gravity(0.0, -9.81, 0.0), Contact(), Friction(0.4), Restitution(0.5)";
    let reference = final_hash(base, 120);
    // The scene must actually exercise friction and restitution for this to mean much.
    assert_ne!(
        reference,
        final_hash("Gravity(0.0, -9.81, 0.0), Contact(), Restitution(0.5)", 120)
    );
    assert_ne!(
        reference,
        final_hash("Gravity(0.0, -9.81, 0.0), Contact(), Friction(0.4)", 120)
    );
    assert_eq!(
        reference,
        final_hash(&format!("{base}, Damping(linear: 0.0, angular: 0.0)"), 120)
    );
    let no_gravity = "Contact(), Friction(0.4), Restitution(0.5)";
    assert_eq!(
        final_hash(no_gravity, 60),
        final_hash(&format!("Gravity(0.0, 0.0, 0.0), {no_gravity}"), 60)
    );
    assert_eq!(
        final_hash("Gravity(0.0, -9.81, 0.0), Contact()", 120),
        final_hash(
            "Gravity(0.0, -9.81, 0.0), Contact(), Friction(0.0), Restitution(0.0)",
            120
        )
    );
}

#[test]
fn two_runs_give_bit_identical_state_hashes() {
    let effects =
        "Gravity(0.0, -9.81, 0.0), Contact(), Friction(0.6), Restitution(0.2), Sleeping()";
    let hashes = |_: usize| {
        let mut w = world(&format!(
            "Scene(dt: 0.016666668, substeps: 4, steps: 1, broad_phase: BruteForce, effects: [{effects}], {SPHERES_ON_PLANE})"
        ));
        (0..200)
            .map(|_| {
                w.step();
                w.state_hash()
            })
            .collect::<Vec<_>>()
    };
    let (a, b) = (hashes(0), hashes(1));
    assert_eq!(a, b);
    assert!(a.windows(2).any(|w| w[0] != w[1]), "the state changes");
}

#[test]
fn quaternion_stays_unit_over_long_spins() {
    let mut w = world(
        "Scene(dt: 0.016666668, substeps: 4, steps: 1, broad_phase: BruteForce,
           bodies: [Body(shape: Box(half_extents: (1.0, 0.2, 0.5)), angular_velocity: (3.0, 5.0, 7.0), rotation: (0.1, 0.2, 0.3, 0.9273618))])",
    );
    let mut worst = 0.0f32;
    for _ in 0..20_000 {
        w.step();
        let q = w.body(BodyId(0)).unwrap().pose().rotation;
        worst = worst.max((q.length() - 1.0).abs());
    }
    assert!(worst <= 1e-6, "norm drift {worst}");
    // It did spin: the orientation is far from where it started.
    let q = w.body(BodyId(0)).unwrap().pose().rotation;
    assert!(q.angle_between(Quat::from_xyzw(0.1, 0.2, 0.3, 0.9273618).normalize()) > 0.1);
}

fn ball(position: Vec3) -> BodyDesc {
    BodyDesc {
        name: None,
        shape: ShapeDesc::Sphere { radius: 0.5 },
        position,
        rotation: Quat::IDENTITY,
        velocity: Vec3::ZERO,
        angular_velocity: Vec3::ZERO,
        kind: BodyKind::Dynamic,
        mass: MassDesc::Mass(1.0),
        bullet: false,
    }
}

#[test]
fn bodies_can_be_added_removed_and_moved_with_begin_and_end_events() {
    let mut w = world(
        "Scene(dt: 0.016666668, steps: 1, broad_phase: BruteForce, effects: [Contact()],
           bodies: [Body(shape: Sphere(radius: 0.5), position: (0.0, 0.0, 0.0))])",
    );
    let first = BodyId(0);
    let second = w.add_body(&ball(Vec3::new(0.9, 0.0, 0.0))).unwrap();
    w.step();
    let begins: Vec<_> = w
        .events()
        .iter()
        .filter(|e| e.kind == ContactEventKind::Begin)
        .collect();
    assert_eq!(begins.len(), 1);
    assert_eq!((begins[0].a, begins[0].b), (first, second));
    assert_eq!(w.report().touching_pairs, 1);
    // The overlap is pushed apart.
    let gap = |w: &World| {
        (w.body(second).unwrap().pose().translation - w.body(first).unwrap().pose().translation)
            .length()
    };
    let before = gap(&w);
    run(&mut w, 30);
    assert!(gap(&w) > before);
    // Teleport away: the contact ends.
    assert!(w.set_pose(second, Pose::from_translation(Vec3::new(10.0, 0.0, 0.0))));
    w.step();
    assert!(w.events().iter().any(|e| e.kind == ContactEventKind::End));
    assert_eq!(w.report().touching_pairs, 0);
    // Bring it back, then remove it: the end event arrives with the next step.
    w.set_pose(second, Pose::from_translation(Vec3::new(0.5, 0.0, 0.0)));
    w.step();
    assert_eq!(w.report().touching_pairs, 1);
    assert!(w.remove_body(second));
    assert!(!w.remove_body(second));
    assert_eq!(w.body_count(), 1);
    w.step();
    assert!(w
        .events()
        .iter()
        .any(|e| e.kind == ContactEventKind::End && e.b == second));
    assert_eq!(w.report().candidate_pairs, 0);
    // The freed handle is reused.
    assert_eq!(w.add_body(&ball(Vec3::new(0.0, 5.0, 0.0))).unwrap(), second);
    // Invalid bodies are refused, not panicked on.
    let mut bad = ball(Vec3::ZERO);
    bad.mass = MassDesc::Mass(0.0);
    assert!(matches!(
        w.add_body(&bad),
        Err(BodyError::Mass {
            mass: 0.0,
            desc: MassDesc::Mass(0.0)
        })
    ));
}

#[test]
fn a_ball_on_the_ground_rests_and_a_bouncing_ball_loses_height() {
    let drop = |effects: &str| {
        let mut w = world(&format!(
            "Scene(dt: 0.016666668, substeps: 4, steps: 1, broad_phase: BruteForce, effects: [Gravity(0.0, -9.81, 0.0), Contact(), {effects}],
               bodies: [Body(shape: Plane(normal: (0.0, 1.0, 0.0), offset: 0.0), kind: Static),
                        Body(shape: Sphere(radius: 0.5), position: (0.0, 3.0, 0.0))])"
        ));
        let mut peak_after_bounce = 0.0f32;
        let mut bounced = false;
        for _ in 0..600 {
            w.step();
            let b = w.body(BodyId(1)).unwrap();
            if b.pose().translation.y < 0.6 {
                bounced = true;
            }
            if bounced {
                peak_after_bounce = peak_after_bounce.max(b.pose().translation.y);
            }
        }
        (
            w.body(BodyId(1)).unwrap().pose().translation.y,
            peak_after_bounce,
        )
    };
    let (rest, peak) = drop("Friction(0.5)");
    assert!((rest - 0.5).abs() < 0.01, "rests at {rest}");
    assert!(peak < 0.65, "no bounce without restitution (peak {peak})");
    let (_, peak) = drop("Restitution(0.8)");
    // From 2.5 m of fall, e = 0.8 returns about e² of it.
    let rebound = peak - 0.5;
    assert!(
        rebound > 0.5 * 0.64 * 2.5 && rebound < 2.5,
        "rebound {rebound}"
    );
}

#[test]
fn every_broad_phase_gives_the_same_simulation() {
    // Pairs come out sorted whatever the broad phase, so the simulation is the same bit
    // for bit.
    let hash = |broad: &str| {
        let mut w = world(&format!(
            "Scene(dt: 0.016666668, substeps: 4, steps: 1, broad_phase: {broad}, effects: [Gravity(0.0, -9.81, 0.0), Contact(), Friction(0.5)], {SPHERES_ON_PLANE})"
        ));
        run(&mut w, 120);
        (w.state_hash(), w.report().touching_pairs)
    };
    let reference = hash("BruteForce");
    assert!(reference.1 > 0);
    for broad in ["SweepAndPrune", "UniformGrid(1.0)", "DynamicBvh"] {
        assert_eq!(hash(broad), reference, "{broad}");
    }
}

#[test]
fn resting_islands_fall_asleep_and_a_falling_body_wakes_them() {
    let mut w = world(
        "Scene(dt: 0.016666668, substeps: 4, steps: 1, broad_phase: SweepAndPrune,
           effects: [Gravity(0.0, -9.81, 0.0), Contact(), Friction(0.6), Sleeping()],
           bodies: [Body(shape: Box(half_extents: (10.0, 0.5, 10.0)), position: (0.0, -0.5, 0.0), kind: Static)],
           generators: [Column(body: Body(shape: Box(half_extents: (0.5, 0.5, 0.5))), count: 3, origin: (0.0, 0.0, 0.0))])",
    );
    let mut slept_at = None;
    for step in 0..300 {
        w.step();
        if w.bodies().skip(1).all(|(_, b)| b.is_sleeping()) {
            slept_at = Some(step);
            break;
        }
    }
    let slept_at = slept_at.expect("the column falls asleep");
    assert!(
        slept_at + 1 >= 30,
        "not before resting for 0.5 s (step {slept_at})"
    );
    w.step();
    assert_eq!(w.report().awake_bodies, 0);
    assert!(!w.report().ran(Stage::IntegrateVelocities) || w.report().awake_bodies == 0);
    let hash = w.state_hash();
    w.step();
    assert_eq!(w.state_hash(), hash, "a sleeping world does not change");
    // A ball dropped on top wakes the whole island once it lands.
    let ball = w.add_body(&ball(Vec3::new(0.0, 4.0, 0.0))).unwrap();
    let mut woke = false;
    for _ in 0..120 {
        w.step();
        if w.bodies()
            .skip(1)
            .filter(|(id, _)| *id != ball)
            .all(|(_, b)| !b.is_sleeping())
        {
            woke = true;
            break;
        }
    }
    assert!(woke, "the column woke up");
}
