//! Time of impact between two moving shapes by conservative advancement on the exact
//! distance (Mirtich 1996; the target and tolerance of Box2D v3's `b2TimeOfImpact`).
//!
//! Each step measures the distance `d` between the shapes' cores and its normal `n` at
//! the current time, bounds how fast any core point can approach along `n` — the
//! relative velocity of the rotation centres along `n`, plus `|n × ω| · r` for each body,
//! `r` the furthest core point from its rotation centre — and advances by the time that
//! bound needs to close `d` down to the target. The bound never underestimates the
//! approach, so the shapes never come closer than the target between steps: a fast body
//! cannot pass through a thin one. For pure translation the bound is exact along `n`,
//! and the steps are those of a ray cast on the Minkowski difference.
//!
//! The cores stop at `target = max(slop, rₐ + r_b − slop)` apart (within
//! `tolerance = slop / 4`): rounded shapes (spheres, capsules) overlap by about the slop
//! at the time returned, polytopes keep a gap of about the slop, so a solver that starts
//! from there finds a contact and no tunnelling. The slop is
//! [`DEFAULT_SLOP_FRACTION`] of the smaller shape's size unless set in [`ToiOptions`].

use crate::contact::Shape;
use crate::distance::support::Core;
use crate::distance::{world_core_distance, CoreDistance};
use crate::{Pose, ROTATION_LENGTH_TOLERANCE};
use glam::{Quat, Vec3};

/// The default linear slop as a fraction of the smaller shape's bounding radius: 0.5 %,
/// Box2D's 5 mm on a 1 m body.
pub const DEFAULT_SLOP_FRACTION: f32 = 0.005;

/// The default cap on advancement steps. A translation converges in a few; the cap
/// matters for fast spins, where the angular bound is loose and each step closes only
/// part of the remaining gap.
pub const DEFAULT_MAX_ITERATIONS: u32 = 64;

/// The motion of a body over the sweep's time `t ∈ [0, 1]`: its rotation centre moves
/// along a straight line while the body turns at a constant rate about a fixed
/// world axis through that centre (several turns if the angle is large).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sweep {
    /// The point the body turns about, in its local frame (its centre of mass).
    pub local_center: Vec3,
    /// The pose at `t = 0`.
    pub start: Pose,
    /// How far the rotation centre moves over the sweep, in the world.
    pub translation: Vec3,
    /// The turn over the sweep as a world-frame scaled axis (unit axis × angle in
    /// radians; any length, so a fast spin over a long step is not folded back to
    /// under half a turn).
    pub rotation: Vec3,
}

impl Sweep {
    /// A body that does not move.
    pub fn still(pose: Pose) -> Sweep {
        Sweep::linear(pose, Vec3::ZERO)
    }

    /// A body translated by `translation` without turning.
    pub fn linear(pose: Pose, translation: Vec3) -> Sweep {
        Sweep {
            local_center: Vec3::ZERO,
            start: pose,
            translation,
            rotation: Vec3::ZERO,
        }
    }

    /// A body moving with constant `linear` velocity (of its rotation centre) and
    /// `angular` velocity (world frame, rad per unit time) for `dt`.
    ///
    /// ```
    /// use impact_narrow::toi::Sweep;
    /// use impact_narrow::Pose;
    /// use glam::Vec3;
    /// let spin = Sweep::from_velocity(Pose::IDENTITY, Vec3::ZERO, Vec3::X, Vec3::Z * 50.0, 0.1);
    /// let half = spin.pose_at(0.5);
    /// assert!((half.translation - Vec3::new(0.05, 0.0, 0.0)).length() < 1e-6);
    /// assert!((half.rotation.angle_between(glam::Quat::from_rotation_z(2.5))) < 1e-5);
    /// ```
    pub fn from_velocity(
        pose: Pose,
        local_center: Vec3,
        linear: Vec3,
        angular: Vec3,
        dt: f32,
    ) -> Sweep {
        Sweep {
            local_center,
            start: pose,
            translation: linear * dt,
            rotation: angular * dt,
        }
    }

    /// The motion from `start` to `end` turning about `local_center` by the shorter arc.
    pub fn between(start: Pose, end: Pose, local_center: Vec3) -> Sweep {
        let mut turn = end.rotation * start.rotation.inverse();
        if turn.w < 0.0 {
            turn = -turn;
        }
        Sweep {
            local_center,
            start,
            translation: end.transform_point(local_center) - start.transform_point(local_center),
            rotation: turn.to_scaled_axis(),
        }
    }

    /// The pose at time `t` (not clamped: `t` outside `[0, 1]` extrapolates).
    #[inline]
    pub fn pose_at(&self, t: f32) -> Pose {
        let center = self.start.transform_point(self.local_center) + self.translation * t;
        let rotation = if self.rotation == Vec3::ZERO {
            self.start.rotation
        } else {
            (Quat::from_scaled_axis(self.rotation * t) * self.start.rotation).normalize()
        };
        Pose {
            translation: center - rotation * self.local_center,
            rotation,
        }
    }

    /// Finite numbers and a unit start rotation (renormalised), or `None`.
    fn checked(&self) -> Option<Sweep> {
        let finite = self.local_center.is_finite()
            && self.start.translation.is_finite()
            && self.start.rotation.is_finite()
            && self.translation.is_finite()
            && self.rotation.is_finite();
        let length = self.start.rotation.length();
        if !finite || !((length - 1.0).abs() <= ROTATION_LENGTH_TOLERANCE) {
            return None;
        }
        let mut out = *self;
        out.start.rotation = self.start.rotation / length;
        Some(out)
    }
}

/// Settings of [`time_of_impact`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ToiOptions {
    /// The linear slop, a length; `None` takes [`DEFAULT_SLOP_FRACTION`] of the smaller
    /// shape's bounding radius (a plane has none).
    pub linear_slop: Option<f32>,
    /// Only impacts at `t <= t_max` are reported (`t_max` is clamped to `[0, 1]`).
    pub t_max: f32,
    /// The most advancement steps; past it the state is
    /// [`ToiFailure::OutOfIterations`] with the last safe `t`.
    pub max_iterations: u32,
}

impl Default for ToiOptions {
    fn default() -> Self {
        ToiOptions {
            linear_slop: None,
            t_max: 1.0,
            max_iterations: DEFAULT_MAX_ITERATIONS,
        }
    }
}

/// How a time-of-impact query ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ToiState {
    /// The shapes reach the target separation at `t`.
    Hit,
    /// The shapes stay further apart than the target until `t_max`.
    Separated,
    /// The shapes already overlap by more than the slop at `t = 0`.
    Overlapping,
    /// No answer; `t` is still a time up to which the shapes stay apart.
    Failed(ToiFailure),
}

/// Why [`time_of_impact`] gave up.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ToiFailure {
    /// A pose, sweep, shape or option was not finite, or a rotation not of unit length.
    InvalidInput,
    /// [`ToiOptions::max_iterations`] steps did not reach the target.
    OutOfIterations,
    /// Rounding put the shapes closer than the target after a step (the step bound is
    /// exact arithmetic's).
    Numerical,
}

/// The answer of [`time_of_impact`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ToiResult {
    /// How the query ended.
    pub state: ToiState,
    /// The time in `[0, t_max]`: of impact for [`ToiState::Hit`], `t_max` for
    /// [`ToiState::Separated`], 0 for [`ToiState::Overlapping`], the last safe time for
    /// [`ToiState::Failed`].
    pub t: f32,
    /// World point midway between the two surfaces' closest points at `t` (zero when
    /// failed on input).
    pub point: Vec3,
    /// Unit normal from a towards b at `t`; zero where the cores overlap or the input
    /// was invalid.
    pub normal: Vec3,
    /// Signed gap between the surfaces at `t` (about minus the slop for rounded shapes,
    /// plus the slop for polytopes at a hit).
    pub distance: f32,
    /// Advancement steps taken.
    pub iterations: u32,
}

/// The first time in `[0, t_max]` at which shape `a` moving by `sweep_a` and shape `b`
/// moving by `sweep_b` come within the target separation (see the [module](self) docs),
/// by conservative advancement on the exact distance.
///
/// A plane is static: its sweep is ignored. Deterministic; never NaN: a non-finite
/// input answers [`ToiFailure::InvalidInput`].
///
/// ```
/// use impact_narrow::contact::Shape;
/// use impact_narrow::toi::{time_of_impact, Sweep, ToiOptions, ToiState};
/// use impact_narrow::{Pose, Sphere};
/// use glam::Vec3;
/// // A 5 cm ball at 1,000 m/s for one 60 Hz step towards a 10 cm wall 5 m away.
/// let ball = Shape::Sphere(Sphere::new(Vec3::ZERO, 0.05).unwrap());
/// let wall = Shape::cuboid(Vec3::new(0.05, 2.0, 2.0)).unwrap();
/// let shot = Sweep::linear(Pose::IDENTITY, Vec3::new(1000.0 / 60.0, 0.0, 0.0));
/// let still = Sweep::still(Pose::from_translation(Vec3::new(5.0, 0.0, 0.0)));
/// let hit = time_of_impact(&ball, shot, &wall, still, ToiOptions::default());
/// assert_eq!(hit.state, ToiState::Hit);
/// // The ball's front reaches the wall's face (x = 4.95) within the slop.
/// let front = 1000.0 / 60.0 * hit.t + 0.05;
/// assert!((front - 4.95).abs() < 1e-3);
/// assert_eq!(hit.normal, Vec3::X);
/// ```
pub fn time_of_impact(
    a: &Shape,
    sweep_a: Sweep,
    b: &Shape,
    sweep_b: Sweep,
    options: ToiOptions,
) -> ToiResult {
    let failed = |why| ToiResult {
        state: ToiState::Failed(why),
        t: 0.0,
        point: Vec3::ZERO,
        normal: Vec3::ZERO,
        distance: 0.0,
        iterations: 0,
    };
    let (ca, ra) = Core::of(a);
    let (cb, rb) = Core::of(b);
    let (Some(mut sa), Some(mut sb)) = (sweep_a.checked(), sweep_b.checked()) else {
        return failed(ToiFailure::InvalidInput);
    };
    let slop_ok = options
        .linear_slop
        .is_none_or(|s| s.is_finite() && s >= 0.0);
    if !ca.is_finite() || !cb.is_finite() || !options.t_max.is_finite() || !slop_ok {
        return failed(ToiFailure::InvalidInput);
    }
    for (core, sweep) in [(&ca, &mut sa), (&cb, &mut sb)] {
        if matches!(core, Core::Plane { .. }) {
            *sweep = Sweep::still(Pose::IDENTITY);
        }
    }
    let t_max = options.t_max.clamp(0.0, 1.0);
    let slop = options
        .linear_slop
        .unwrap_or_else(|| default_slop(&ca, ra, &sa, &cb, rb, &sb));
    let total_radius = ra + rb;
    let target = slop.max(total_radius - slop);
    let tolerance = 0.25 * slop;
    let reach_a = ca.reach_from(sa.local_center);
    let reach_b = cb.reach_from(sb.local_center);
    let relative = sb.translation - sa.translation;

    let mut t = 0.0f32;
    let mut hint = Vec3::ZERO;
    let mut iterations = 0;
    let at = |state, t: f32, d: &CoreDistance, iterations| ToiResult {
        state,
        t,
        point: 0.5 * (d.point_a + d.normal * ra + d.point_b - d.normal * rb),
        normal: d.normal,
        distance: d.distance - total_radius,
        iterations,
    };
    while iterations < options.max_iterations {
        let d = world_core_distance(&ca, &sa.pose_at(t), &cb, &sb.pose_at(t), hint);
        iterations += 1;
        let below = d.overlap || d.distance < target - tolerance;
        if below && t == 0.0 {
            return at(ToiState::Overlapping, 0.0, &d, iterations);
        }
        if below {
            return at(ToiState::Failed(ToiFailure::Numerical), t, &d, iterations);
        }
        if d.distance <= target + tolerance {
            return at(ToiState::Hit, t, &d, iterations);
        }
        let n = d.normal;
        let rate = -n.dot(relative)
            + n.cross(sa.rotation).length() * reach_a
            + n.cross(sb.rotation).length() * reach_b;
        // Also false for NaN: no approach along n, so none at all.
        if !(rate > 0.0) {
            return at(ToiState::Separated, t_max, &d, iterations);
        }
        let next = t + (d.distance - target) / rate;
        if !(next < t_max) {
            return at(ToiState::Separated, t_max, &d, iterations);
        }
        // A step below f32's resolution of t would repeat this one forever.
        if next <= t {
            return at(ToiState::Hit, t, &d, iterations);
        }
        t = next;
        hint = n;
    }
    let d = world_core_distance(&ca, &sa.pose_at(t), &cb, &sb.pose_at(t), hint);
    at(
        ToiState::Failed(ToiFailure::OutOfIterations),
        t,
        &d,
        iterations,
    )
}

/// [`DEFAULT_SLOP_FRACTION`] of the smaller shape's bounding radius (core extent / 2 plus
/// radius; planes excluded), at least a few f32 ulps of the coordinates involved.
fn default_slop(ca: &Core, ra: f32, sa: &Sweep, cb: &Core, rb: f32, sb: &Sweep) -> f32 {
    let size = |c: &Core, r: f32| match c {
        Core::Plane { .. } => f32::INFINITY,
        _ => 0.5 * c.extent() + r,
    };
    let (za, zb) = (size(ca, ra), size(cb, rb));
    let smaller = za.min(zb);
    let size = if smaller > 0.0 && smaller.is_finite() {
        smaller
    } else {
        // A point: its partner's size, or nothing.
        let larger = za.max(zb);
        if larger.is_finite() {
            larger
        } else {
            0.0
        }
    };
    let magnitude = [
        sa.start.translation,
        sb.start.translation,
        sa.start.translation + sa.translation,
        sb.start.translation + sb.translation,
    ]
    .iter()
    .map(|v| v.abs().max_element())
    .fold(size, f32::max);
    (DEFAULT_SLOP_FRACTION * size).max(32.0 * f32::EPSILON * magnitude.max(f32::MIN_POSITIVE))
}
