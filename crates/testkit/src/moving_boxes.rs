//! The broad-phase benchmark scene, shared by the broad benchmark, the scaling example,
//! the broad tests and the report: boxes on a jittered lattice (ids in lattice order, as bodies created row by row),
//! oscillating about their rest point and spinning, so their AABBs drift and grow and
//! shrink coherently from frame to frame. The lattice spacing keeps the density, and so
//! the pairs per body, constant as `n` grows.

use crate::Rng;
use glam::{Mat3, Quat, Vec3};
use impact_broad::BroadPhase;
use impact_narrow::{Aabb, Obb};
use std::f32::consts::TAU;

/// Which sizes the boxes have, and how many move.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sizes {
    /// Half extents log-uniform over an 8x range, one box in 100 four times larger; all
    /// moving.
    Mixed,
    /// Every box a cube of half extent 0.5; all moving.
    Uniform,
    /// Mixed sizes, one box in ten moving and the rest at rest (a settled pile with a
    /// few bodies awake): only the moving ones are updated each frame.
    Resting,
}

impl Sizes {
    /// Every scene, in benchmark order.
    pub const ALL: [Sizes; 3] = [Sizes::Mixed, Sizes::Uniform, Sizes::Resting];

    /// The scene name used in benchmark ids.
    pub fn name(self) -> &'static str {
        match self {
            Sizes::Mixed => "mixed",
            Sizes::Uniform => "uniform",
            Sizes::Resting => "resting",
        }
    }
}

impl std::str::FromStr for Sizes {
    type Err = String;

    /// The scene of a [`Sizes::name`].
    fn from_str(s: &str) -> Result<Self, String> {
        Sizes::ALL
            .into_iter()
            .find(|z| z.name() == s)
            .ok_or_else(|| format!("unknown scene {s:?} (mixed, uniform or resting)"))
    }
}

#[derive(Clone, Copy, Debug)]
struct Body {
    rest: Vec3,
    amplitude: Vec3,
    phase: Vec3,
    half: Vec3,
    spin_axis: Vec3,
    spin: f32,
    /// Initial angle: the AABBs' size distribution is the same from the first frame on.
    angle: f32,
}

impl Body {
    fn moves(&self) -> bool {
        self.spin != 0.0 || self.amplitude != Vec3::ZERO
    }
}

/// `n` moving boxes.
#[derive(Clone, Debug)]
pub struct MovingBoxes {
    bodies: Vec<Body>,
}

/// Lattice spacing: about one overlapping neighbour per box on the mixed scene.
pub const SPACING: f32 = 2.0;
/// One oscillation every this many frames (per-frame drift about 0.03).
pub const PERIOD: f32 = 180.0;

impl MovingBoxes {
    /// A scene of `n` boxes of the given sizes, from `seed`.
    pub fn new(sizes: Sizes, n: usize, seed: u64) -> Self {
        let mut rng = Rng::new(seed);
        let side = (n as f64).cbrt().ceil().max(1.0) as usize;
        let bodies = (0..n)
            .map(|i| {
                let cell = Vec3::new(
                    (i % side) as f32,
                    ((i / side) % side) as f32,
                    (i / (side * side)) as f32,
                );
                let jitter = rng.vec_in(0.3);
                let half = match sizes {
                    Sizes::Uniform => Vec3::splat(0.5),
                    Sizes::Mixed | Sizes::Resting => {
                        let base = 0.15 * 8f32.powf(rng.unit());
                        let big = if rng.below(100) == 0 { 4.0 } else { 1.0 };
                        rng.vec(0.6, 1.4) * base * big
                    }
                };
                let still = sizes == Sizes::Resting && rng.below(10) != 0;
                let motion = if still { 0.0 } else { 1.0 };
                Body {
                    rest: (cell + jitter) * SPACING,
                    amplitude: rng.vec(0.3, 0.9) * motion,
                    phase: rng.vec(0.0, TAU),
                    half,
                    spin_axis: rng.direction(),
                    spin: rng.range(-0.03, 0.03) * motion,
                    angle: rng.range(0.0, TAU),
                }
            })
            .collect();
        MovingBoxes { bodies }
    }

    /// Number of boxes.
    pub fn len(&self) -> usize {
        self.bodies.len()
    }

    /// Whether the scene is empty.
    pub fn is_empty(&self) -> bool {
        self.bodies.is_empty()
    }

    /// Feeds one frame of boxes from [`Self::aabbs_at`] (ids = indices): all inserted on
    /// the first frame, the moving ones updated after.
    pub fn feed(&self, phase: &mut dyn BroadPhase, boxes: &[Aabb], first: bool) {
        for (id, (b, body)) in boxes.iter().zip(&self.bodies).enumerate() {
            if first {
                phase.insert(id as u32, *b);
            } else if body.moves() {
                phase.update(id as u32, *b);
            }
        }
    }

    /// The boxes' AABBs at `frame`, into `out` (cleared first).
    pub fn aabbs_at(&self, frame: u32, out: &mut Vec<Aabb>) {
        out.clear();
        out.extend(self.bodies.iter().map(|b| {
            let (centre, r, half) = b.at(frame);
            // The AABB of a rotated box: |R| times the half extents.
            let h = Mat3::from_cols(r.x_axis.abs(), r.y_axis.abs(), r.z_axis.abs()) * half;
            Aabb {
                min: centre - h,
                max: centre + h,
            }
        }));
    }

    /// The boxes themselves at `frame` (the exact shapes whose AABBs
    /// [`Self::aabbs_at`] gives), into `out` (cleared first): for counting the reported
    /// pairs whose boxes do not actually touch.
    pub fn obbs_at(&self, frame: u32, out: &mut Vec<Obb>) {
        out.clear();
        out.extend(self.bodies.iter().map(|b| {
            let (center, axes, half_extents) = b.at(frame);
            Obb {
                center,
                half_extents,
                axes,
            }
        }));
    }
}

impl Body {
    /// Centre, rotation and half extents at `frame`.
    fn at(&self, frame: u32) -> (Vec3, Mat3, Vec3) {
        let t = frame as f32;
        let w = TAU / PERIOD;
        let s = Vec3::new(
            (w * t + self.phase.x).sin(),
            (w * t + self.phase.y).sin(),
            (w * t + self.phase.z).sin(),
        );
        let r = Mat3::from_quat(Quat::from_axis_angle(
            self.spin_axis,
            self.angle + self.spin * t,
        ));
        (self.rest + self.amplitude * s, r, self.half)
    }
}
