//! Section 4: what the simulation's accuracy settings cost (impact-sim on a stack scene).
//!
//! Every run loads the scene, changes one setting, settles for `settle_steps`, then
//! measures for `measure_steps`: the deepest penetration while measuring, the drift (the
//! largest displacement of any body over the measured steps; a standing stack drifts
//! ~0), and wall ms per step over the whole run.

use crate::plot::{self, Chart, Series};
use crate::table::{sig, Table};
use crate::{Progress, Report, ReportConfig, ReportError};
use glam::{DVec3, Quat, Vec3};
use impact_sim::scene::{BodyDesc, BodyKind, Scene};
use impact_sim::World;
use impact_testkit::Rng;
use plotters::chart::SeriesLabelPosition;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// One substeps × iterations setting.
#[derive(Clone, Debug, PartialEq)]
pub struct SolverRow {
    /// Substeps per step.
    pub substeps: u32,
    /// Solver iterations per substep.
    pub iterations: u32,
    /// Deepest penetration while measuring, metres.
    pub max_penetration: f64,
    /// Largest displacement of a body over the measured steps, metres.
    pub drift: f64,
    /// Largest distance of a body's final position from its initial one, metres: a stack
    /// that fell has metres, one that stood millimetres.
    pub displacement: f64,
    /// Wall ms per step.
    pub ms_per_step: f64,
}

/// Reduced (≤ 4 points) against unreduced manifolds.
#[derive(Clone, Debug, PartialEq)]
pub struct ReductionRow {
    /// The scene (and how it was changed).
    pub scene: String,
    /// Whether manifolds were reduced.
    pub reduced: bool,
    /// Penetrating manifold points per touching pair (mean over the measured steps).
    pub points_per_pair: f64,
    /// Mean body speed over the measured steps, m/s.
    pub jitter: f64,
    /// Deepest penetration while measuring, metres.
    pub max_penetration: f64,
    /// Largest displacement over the measured steps, metres.
    pub drift: f64,
    /// Largest distance of a body's final position from its initial one, metres.
    pub displacement: f64,
    /// Wall ms per step.
    pub ms_per_step: f64,
}

/// The scene shifted away from the origin.
#[derive(Clone, Debug, PartialEq)]
pub struct ShiftRow {
    /// Distance of the shift, metres.
    pub offset: f64,
    /// Largest difference of a body's final position (shift removed) from the
    /// unshifted run's, metres.
    pub pose_error: f64,
    /// Largest displacement over the measured steps, metres.
    pub drift: f64,
    /// Mean body speed over the measured steps, m/s (resting jitter).
    pub jitter: f64,
}

/// A heavy unit cube resting on a 1 kg one at one mass ratio.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct MassRatioRow {
    /// Heavy over light mass.
    pub ratio: f64,
    /// Deepest penetration while measuring, metres.
    pub max_penetration: f64,
    /// Largest sideways distance of either box from where it was built, metres: a light
    /// box squeezed out from under the heavy one has moved, a standing stack has not.
    pub sideways: f64,
    /// Wall ms per step.
    pub ms_per_step: f64,
}

#[derive(Clone, Debug, Default)]
pub(crate) struct Notes {
    pub scene: String,
    pub bodies: usize,
    pub dt: f32,
    pub default_substeps: u32,
    pub default_iterations: u32,
    /// The mass-ratio sweep (kept here, beside the section's other scene notes, since
    /// it is this section's alone).
    pub mass_ratio: Vec<MassRatioRow>,
}

pub(crate) struct Measured {
    pub solver: Vec<SolverRow>,
    pub reduction: Vec<ReductionRow>,
    pub shift: Vec<ShiftRow>,
    pub notes: Notes,
}

fn settings(config: &ReportConfig) -> (Vec<u32>, Vec<u32>) {
    if config.quick {
        (vec![1, 4], vec![1, 2])
    } else {
        (vec![1, 2, 4, 8], vec![1, 2, 4])
    }
}

fn offsets() -> [f64; 5] {
    [0.0, 1e2, 1e3, 1e4, 1e5]
}

/// Heavy over light masses of the two-box stack, 1:1 … 1:10⁴.
fn mass_ratios() -> [f64; 5] {
    [1.0, 1e1, 1e2, 1e3, 1e4]
}

/// Two unit cubes on the ground, the upper `ratio` times the 1 kg lower one, with the
/// default settings.
fn heavy_on_light(ratio: f64) -> Result<Scene, ReportError> {
    let text = format!(
        "Scene(name: \"heavy_on_light\", dt: 0.016666668, substeps: 4, iterations: 1, steps: 1,
           broad_phase: SweepAndPrune,
           effects: [Gravity(0.0, -9.81, 0.0), Contact(), Friction(0.5)],
           bodies: [
             Body(shape: Box(half_extents: (5.0, 0.5, 5.0)), position: (0.0, -0.5, 0.0), kind: Static),
             Body(shape: Box(half_extents: (0.5, 0.5, 0.5)), position: (0.0, 0.5, 0.0), mass: Mass(1.0)),
             Body(shape: Box(half_extents: (0.5, 0.5, 0.5)), position: (0.0, 1.5, 0.0), mass: Mass({ratio:?})),
           ])"
    );
    Scene::from_ron_str(&text, "heavy_on_light").map_err(|e| ReportError::Input(e.to_string()))
}

fn mass_ratio_row(ratio: f64, config: &ReportConfig) -> Result<MassRatioRow, ReportError> {
    let scene = heavy_on_light(ratio)?;
    let run = simulate(&scene, config)?;
    let built = scene
        .resolve()
        .map_err(|e| ReportError::Input(e.to_string()))?;
    let sideways = built
        .iter()
        .zip(&run.final_positions)
        .map(|(b, p)| {
            let d = *p - b.position.as_dvec3();
            d.x.hypot(d.z)
        })
        .fold(0.0, f64::max);
    Ok(MassRatioRow {
        ratio,
        max_penetration: run.max_penetration,
        sideways,
        ms_per_step: run.ms_per_step,
    })
}

pub(crate) fn work_units(config: &ReportConfig) -> u64 {
    let (s, i) = settings(config);
    (s.len() * i.len() + 4 + offsets().len() + mass_ratios().len()) as u64
}

struct Run {
    max_penetration: f64,
    drift: f64,
    displacement: f64,
    ms_per_step: f64,
    points_per_pair: f64,
    jitter: f64,
    /// Final positions, in body order, in f64.
    final_positions: Vec<DVec3>,
}

fn positions(world: &World) -> Vec<DVec3> {
    world
        .bodies()
        .map(|(_, b)| b.pose().translation.as_dvec3())
        .collect()
}

fn simulate(scene: &Scene, config: &ReportConfig) -> Result<Run, ReportError> {
    let mut world = World::from_scene(scene).map_err(|e| ReportError::Input(e.to_string()))?;
    let initial = positions(&world);
    let start = Instant::now();
    let failed = |e: impact_sim::WorldError| ReportError::Input(format!("{}: {e}", scene.name));
    for _ in 0..config.settle_steps {
        world.step().map_err(failed)?;
    }
    let settled = positions(&world);
    let (mut pen, mut points, mut pairs, mut speed, mut drift) = (0.0f64, 0.0, 0.0, 0.0, 0.0f64);
    for _ in 0..config.measure_steps {
        let r = world.step().map_err(failed)?;
        pen = pen.max(r.max_penetration as f64);
        points += r.contact_points as f64;
        pairs += r.touching_pairs as f64;
        let n = world.body_count().max(1) as f64;
        speed += world
            .bodies()
            .map(|(_, b)| b.velocity().length() as f64)
            .sum::<f64>()
            / n;
        for ((_, b), p0) in world.bodies().zip(&settled) {
            drift = drift.max((b.pose().translation.as_dvec3() - *p0).length());
        }
    }
    let steps = (config.settle_steps + config.measure_steps).max(1) as f64;
    let measured = config.measure_steps.max(1) as f64;
    let last = positions(&world);
    let displacement = initial
        .iter()
        .zip(&last)
        .map(|(a, b)| (*a - *b).length())
        .fold(0.0, f64::max);
    Ok(Run {
        max_penetration: pen,
        drift,
        displacement,
        ms_per_step: start.elapsed().as_secs_f64() * 1e3 / steps,
        points_per_pair: points / pairs.max(1.0),
        jitter: speed / measured,
        final_positions: last,
    })
}

/// The scene with generators expanded and every body changed by `f`.
fn with_bodies(scene: &Scene, f: impl FnMut(BodyDesc) -> BodyDesc) -> Result<Scene, ReportError> {
    let bodies: Vec<BodyDesc> = scene
        .resolve()
        .map_err(|e| ReportError::Input(e.to_string()))?
        .into_iter()
        .map(f)
        .collect();
    Ok(Scene {
        bodies,
        generators: Vec::new(),
        ..scene.clone()
    })
}

/// The scene with every body moved by `offset`.
fn shifted(scene: &Scene, offset: Vec3) -> Result<Scene, ReportError> {
    with_bodies(scene, |b| BodyDesc {
        position: b.position + offset,
        ..b
    })
}

/// Largest yaw of the reduction scene's dynamic bodies, radians: two stacked boxes
/// turned against each other about the vertical meet in an octagon, so their raw
/// manifold has 8 points, and which 4 the solver gets decides whether the stack stands.
const MAX_YAW: f32 = std::f32::consts::FRAC_PI_4;

/// The scene with every dynamic body turned about the vertical by a random angle of up
/// to [`MAX_YAW`].
fn yawed(scene: &Scene, seed: u64) -> Result<Scene, ReportError> {
    let mut rng = Rng::new(seed);
    with_bodies(scene, |b| {
        if b.kind != BodyKind::Dynamic {
            return b;
        }
        let yaw = Quat::from_rotation_y(rng.range(0.0, MAX_YAW));
        BodyDesc {
            rotation: (yaw * b.rotation).normalize(),
            ..b
        }
    })
}

pub(crate) fn measure(config: &ReportConfig, progress: &Progress) -> Result<Measured, ReportError> {
    let path = config.scenes_dir.join(&config.sim_scene);
    let scene = Scene::load(&path).map_err(|e| ReportError::Input(e.to_string()))?;
    let mut notes = Notes {
        scene: config.sim_scene.clone(),
        bodies: scene.resolve().map_or(0, |b| b.len()),
        dt: scene.dt,
        default_substeps: scene.substeps,
        default_iterations: scene.iterations,
        mass_ratio: Vec::new(),
    };
    let (substeps, iterations) = settings(config);
    let mut solver = Vec::new();
    for &it in &iterations {
        for &sub in &substeps {
            let run = simulate(
                &Scene {
                    substeps: sub,
                    iterations: it,
                    ..scene.clone()
                },
                config,
            )?;
            solver.push(SolverRow {
                substeps: sub,
                iterations: it,
                max_penetration: run.max_penetration,
                drift: run.drift,
                displacement: run.displacement,
                ms_per_step: run.ms_per_step,
            });
            progress.tick("simulation: substeps × iterations");
        }
    }
    let mut reduction = Vec::new();
    let other = config.scenes_dir.join(&config.reduction_scene);
    let other = Scene::load(&other).map_err(|e| ReportError::Input(e.to_string()))?;
    let scenes = [
        (config.sim_scene.clone(), scene.clone()),
        (
            format!("{}, each box yawed 0–45°", config.reduction_scene),
            yawed(&other, config.seed)?,
        ),
    ];
    for (name, base) in &scenes {
        for reduced in [true, false] {
            let run = simulate(
                &Scene {
                    reduce_contacts: reduced,
                    ..base.clone()
                },
                config,
            )?;
            reduction.push(ReductionRow {
                scene: name.clone(),
                reduced,
                points_per_pair: run.points_per_pair,
                jitter: run.jitter,
                max_penetration: run.max_penetration,
                drift: run.drift,
                displacement: run.displacement,
                ms_per_step: run.ms_per_step,
            });
            progress.tick("simulation: contact reduction");
        }
    }
    let mut shift = Vec::new();
    let mut reference: Option<Vec<DVec3>> = None;
    let dir = Vec3::ONE.normalize();
    for d in offsets() {
        let offset = dir * d as f32;
        let run = simulate(&shifted(&scene, offset)?, config)?;
        let unshifted: Vec<DVec3> = run
            .final_positions
            .iter()
            .map(|p| *p - offset.as_dvec3())
            .collect();
        let pose_error = match &reference {
            Some(r) => r
                .iter()
                .zip(&unshifted)
                .map(|(a, b)| (*a - *b).length())
                .fold(0.0, f64::max),
            None => 0.0,
        };
        if reference.is_none() {
            reference = Some(unshifted);
        }
        shift.push(ShiftRow {
            offset: d,
            pose_error,
            drift: run.drift,
            jitter: run.jitter,
        });
        progress.tick("simulation: shifted from the origin");
    }
    for ratio in mass_ratios() {
        notes.mass_ratio.push(mass_ratio_row(ratio, config)?);
        progress.tick("simulation: heavy on light");
    }
    Ok(Measured {
        solver,
        reduction,
        shift,
        notes,
    })
}

pub(crate) fn plots(m: &Measured, dir: &Path) -> Result<Vec<PathBuf>, ReportError> {
    let mut its: Vec<u32> = m.solver.iter().map(|r| r.iterations).collect();
    its.sort_unstable();
    its.dedup();
    let series: Vec<Series> = its
        .iter()
        .map(|&it| Series {
            name: format!("{it} iteration(s), substeps 1→8; max penetration"),
            points: m
                .solver
                .iter()
                .filter(|r| r.iterations == it)
                .map(|r| (r.ms_per_step, r.max_penetration))
                .collect(),
        })
        .chain(its.iter().map(|&it| {
            Series {
                name: format!("{it} iteration(s); drift (0 not drawn)"),
                points: m
                    .solver
                    .iter()
                    .filter(|r| r.iterations == it)
                    .map(|r| (r.ms_per_step, r.drift))
                    .collect(),
            }
        }))
        .collect();
    let solver = plot::draw(
        dir,
        &Chart {
            file: "sim_solver.svg",
            title: "Substeps and iterations: penetration and drift against ms per step",
            x_label: "ms per step (log)",
            y_label: "metres (log)",
            log_x: true,
            log_y: true,
            lines: true,
            legend: Some(SeriesLabelPosition::UpperRight),
        },
        &series,
        &[],
    )?;
    let shifted: Vec<&ShiftRow> = m.shift.iter().filter(|r| r.offset > 0.0).collect();
    let shift = plot::draw(
        dir,
        &Chart {
            file: "sim_shift.svg",
            title: "f32 error against distance from the origin",
            x_label: "distance of the scene from the origin, m (log)",
            y_label: "metres or m/s (log)",
            log_x: true,
            log_y: true,
            lines: true,
            legend: Some(SeriesLabelPosition::LowerRight),
        },
        &[
            Series {
                name: "final position error vs unshifted run (m)".into(),
                points: shifted.iter().map(|r| (r.offset, r.pose_error)).collect(),
            },
            Series {
                name: "drift while resting (m; 0 = frozen, not drawn)".into(),
                points: shifted.iter().map(|r| (r.offset, r.drift)).collect(),
            },
            Series {
                name: "mean speed while resting (m/s)".into(),
                points: shifted.iter().map(|r| (r.offset, r.jitter)).collect(),
            },
        ],
        &[],
    )?;
    let ratios = &m.notes.mass_ratio;
    let heavy = plot::draw(
        dir,
        &Chart {
            file: "sim_mass_ratio.svg",
            title: "Heavy on light: a unit cube on a 1 kg one",
            x_label: "mass ratio, heavy : light (log)",
            y_label: "metres or ms (log)",
            log_x: true,
            log_y: true,
            lines: true,
            legend: Some(SeriesLabelPosition::UpperLeft),
        },
        &[
            Series {
                name: "deepest resting penetration (m)".into(),
                points: ratios
                    .iter()
                    .map(|r| (r.ratio, r.max_penetration))
                    .collect(),
            },
            Series {
                name: "ms per step".into(),
                points: ratios.iter().map(|r| (r.ratio, r.ms_per_step)).collect(),
            },
        ],
        &[],
    )?;
    Ok(vec![solver, shift, heavy])
}

pub(crate) fn section(config: &ReportConfig, r: &Report, notes: &Notes) -> String {
    let mut s = format!(
        "## 4. Simulation\n\nScene `fixtures/scenes/{}` ({} bodies, dt {:.4} s; its own \
         setting is {} substeps × {} iteration). Each run settles {} steps and measures {} \
         more: max penetration while measuring, drift = the largest displacement of a body \
         over the measured steps, moved = the largest distance of a body's final position \
         from its initial one (a stack that fell moves metres), ms per step over the whole \
         run.\n\n",
        notes.scene,
        notes.bodies,
        notes.dt,
        notes.default_substeps,
        notes.default_iterations,
        config.settle_steps,
        config.measure_steps
    );
    let mut t = Table::new(&[
        "substeps",
        "iterations",
        "max penetration mm",
        "drift mm",
        "moved m",
        "ms per step",
    ]);
    for row in &r.solver {
        t.row(vec![
            row.substeps.to_string(),
            row.iterations.to_string(),
            sig(row.max_penetration * 1e3),
            sig(row.drift * 1e3),
            sig(row.displacement),
            sig(row.ms_per_step),
        ]);
    }
    s.push_str(&t.render());
    s.push_str("![penetration and drift against ms per step](sim_solver.svg)\n\n");
    s.push_str(
        "Contact reduction (`WorldConfig::reduce_contacts`): reduced = at most 4 points \
         per manifold (deepest, then largest area); unreduced = the raw manifold (box–box \
         up to 8 points), of which the solver, which holds 4 points per pair, uses the \
         first 4 in clipping order. So the comparison is *choosing* 4 points against \
         taking any 4; solving all 8 would need an 8-point solver. The stack scene's \
         aligned faces give 4 points anyway (a control); the yawed column's octagons \
         give 8.\n\n",
    );
    let mut t = Table::new(&[
        "scene",
        "manifolds",
        "points per touching pair",
        "mean speed m/s",
        "max penetration mm",
        "drift mm",
        "moved m",
        "ms per step",
    ]);
    for row in &r.reduction {
        t.row(vec![
            format!("`{}`", row.scene),
            if row.reduced {
                "reduced to 4"
            } else {
                "raw (first 4 solved)"
            }
            .into(),
            sig(row.points_per_pair),
            sig(row.jitter),
            sig(row.max_penetration * 1e3),
            sig(row.drift * 1e3),
            sig(row.displacement),
            sig(row.ms_per_step),
        ]);
    }
    s.push_str(&t.render());
    // A stack that falls in both modes says nothing about the reduction: say so.
    let yawed: Vec<&ReductionRow> = r.reduction.iter().skip(2).collect();
    if !yawed.is_empty() && yawed.iter().all(|row| row.displacement > 0.1) {
        s.push_str(
            "The yawed column falls in both modes (a body moved more than 0.1 m): that row measures a \
             collapse, not the reduction. Since it falls either way, the cause is upstream \
             of the reduction: the box–box manifolds of faces turned against each other, or \
             the solver.\n\n",
        );
    }
    s.push_str(
        "f32 error against distance from the origin: the same scene with every body \
         moved by d along (1, 1, 1)/√3. Pose error = the largest difference of a body's \
         final position, shift removed, from the unshifted run's; f32 spacing at d is \
         about d × 1.2e-7. A drift of exactly 0 means no body moved at all: a resting \
         body's per-step displacement below half the spacing rounds away.\n\n",
    );
    let mut t = Table::new(&[
        "distance m",
        "f32 spacing m",
        "final pose error m",
        "drift m",
        "mean speed m/s",
    ]);
    for row in &r.shift {
        t.row(vec![
            sig(row.offset),
            sig(row.offset * f32::EPSILON as f64),
            sig(row.pose_error),
            sig(row.drift),
            sig(row.jitter),
        ]);
    }
    s.push_str(&t.render());
    s.push_str("![f32 error against distance from the origin](sim_shift.svg)\n\n");
    s.push_str(
        "Heavy on light: a unit cube of 1 … 10⁴ kg resting on a 1 kg one on the ground, \
         default settings (4 substeps × 1 iteration, 30 Hz contacts), settled and measured \
         as above. A soft contact's spring is relative to the pair's effective mass (the \
         light box's), so without help it would rest compressed by ratio × g / ω² (28 cm \
         at 1:1,000); the solver lets a body under one more than 10 times heavier act at \
         most 10 times lighter in that contact, which bounds it at 11 g / ω² ≈ 3 mm \
         (`docs/heavy-on-light.md`). Sideways = how far either box ended from where it \
         was built (a light box squeezed out moves; a standing stack does not).\n\n",
    );
    let mut t = Table::new(&[
        "mass ratio",
        "max penetration mm",
        "sideways mm",
        "ms per step",
    ]);
    for row in &notes.mass_ratio {
        t.row(vec![
            format!("1:{}", row.ratio),
            sig(row.max_penetration * 1e3),
            sig(row.sideways * 1e3),
            sig(row.ms_per_step),
        ]);
    }
    s.push_str(&t.render());
    s.push_str("![heavy on light: penetration and ms per step against the mass ratio](sim_mass_ratio.svg)\n\n");
    s
}
