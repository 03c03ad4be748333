//! Time of impact between two moving shapes by conservative advancement on the exact
//! distance (Mirtich 1996; the target and tolerance of Box2D v3's `b2TimeOfImpact`).
//!
//! Each step measures the distance `d` between the shapes' cores and its normal `n` at
//! the current time, bounds how fast any core point can approach along `n` — the
//! relative velocity of the rotation centres along `n`, plus `|n × ω| · r` for each body,
//! `r` the furthest core point from its rotation centre — and advances by the time that
//! bound needs to close `d` down to the target. The bound never underestimates the
//! approach, so the shapes never come closer than the target between steps: a fast body
//! cannot pass through a thin one.
//!
//! For pure translation the bound is exact along `n`, and three cases skip the stepping
//! on converged distances: a plane against anything and sphere–sphere are closed forms
//! (the deepest point does not change; a quadratic), and pairs whose distance needs GJK
//! (capsule–box, box–box, anything but a plane against a polytope) are cast by GJK ray
//! casting (van den Bergen 2004, Box2D v3's `b2ShapeCast`): the same advancement, on
//! each support point's separating plane instead of on a converged distance, with the
//! simplex kept across steps. Should rounding stall it, the stepping above takes over
//! from the time reached.
//!
//! The cores stop at `target = max(slop, rₐ + r_b − slop)` apart (within
//! `tolerance = slop / 4`): rounded shapes (spheres, capsules) overlap by about the slop
//! at the time returned, polytopes keep a gap of about the slop, so a solver that starts
//! from there finds a contact and no tunnelling. The slop is
//! [`DEFAULT_SLOP_FRACTION`] of the smaller shape's size unless set in [`ToiOptions`].

// `!(x > 0.0)` and the like are deliberate: they also take the NaN branch, which
// `x <= 0.0` would not.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use crate::contact::Shape;
use crate::distance::support::{BoxCore, Core, Placed};
use crate::distance::{
    gjk_cast, local_core_distance, uses_gjk, CastEnd, CoreDistance, GJK_TOLERANCE,
};
use crate::{Pose, Sphere, ROTATION_LENGTH_TOLERANCE};
use glam::{Mat3, Mat3A, Quat, Vec3, Vec3A, Vec4, Vec4Swizzles};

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
// `repr(C)` in this field order puts the start pose's translation and the sweep's
// translation on 16-byte boundaries: a sweep the caller has just written is then read by
// single aligned loads that its stores forward to, where a load across two of them
// would wait for both to reach the cache.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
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
        const LO: f32 = (1.0 - ROTATION_LENGTH_TOLERANCE) * (1.0 - ROTATION_LENGTH_TOLERANCE);
        const HI: f32 = (1.0 + ROTATION_LENGTH_TOLERANCE) * (1.0 + ROTATION_LENGTH_TOLERANCE);
        // x · 0 is 0 for every finite x and NaN otherwise, so one comparison checks all
        // twelve numbers (a sum of the numbers themselves could overflow).
        let zeros = self.local_center * 0.0
            + self.start.translation * 0.0
            + self.translation * 0.0
            + self.rotation * 0.0;
        let finite = zeros == Vec3::ZERO;
        // Not finite (NaN or ∞) is outside the range too.
        let length_squared = self.start.rotation.length_squared();
        if !finite || !(LO..=HI).contains(&length_squared) {
            return None;
        }
        let mut out = *self;
        // Already unit to f32 precision (the common case): left as it is.
        if (length_squared - 1.0).abs() > 4.0 * f32::EPSILON {
            out.start.rotation = self.start.rotation / length_squared.sqrt();
        }
        Some(out)
    }
}

/// Settings of [`time_of_impact`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ToiOptions {
    /// The linear slop, a positive length; `None` takes [`DEFAULT_SLOP_FRACTION`] of the
    /// smaller shape's bounding radius (half its core's extent plus its radius; a plane
    /// has none), at least 32 f32 ulps of the coordinates the sweeps reach.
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
    /// World point midway between the two surfaces' closest points at `t` (for
    /// [`ToiState::Separated`], at the last time measured; zero when failed on input).
    pub point: Vec3,
    /// Unit normal from a towards b where `point` was measured; zero where the cores
    /// overlap or the input was invalid.
    pub normal: Vec3,
    /// Signed gap between the surfaces where `point` was measured (at a hit about minus
    /// the slop for rounded shapes, plus the slop for polytopes).
    pub distance: f32,
    /// Advancement steps taken: distance evaluations, or support points for a
    /// translation of a pair that goes through GJK (cast by GJK ray casting, which
    /// advances on each support point's separating plane).
    pub iterations: u32,
}

/// The first time in `[0, t_max]` at which shape `a` moving by `sweep_a` and shape `b`
/// moving by `sweep_b` come within the target separation (see the [module](self) docs),
/// by conservative advancement on the exact distance.
///
/// A plane is static: its sweep is not read (so not checked). Deterministic; never NaN:
/// a non-finite input answers [`ToiFailure::InvalidInput`].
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
/// let hit = time_of_impact(&ball, &shot, &wall, &still, ToiOptions::default());
/// assert_eq!(hit.state, ToiState::Hit);
/// // The ball's front reaches the wall's face (x = 4.95) within the slop.
/// let front = 1000.0 / 60.0 * hit.t + 0.05;
/// assert!((front - 4.95).abs() < 1e-3);
/// assert_eq!(hit.normal, Vec3::X);
/// ```
// Not inlined: the dispatch is one call however many pairs a caller's code names. The
// sweeps by reference: a sweep is 80 bytes, and a copy made for the call would be read
// back before its stores have left the store buffer.
#[inline(never)]
pub fn time_of_impact(
    a: &Shape,
    sweep_a: &Sweep,
    b: &Shape,
    sweep_b: &Sweep,
    options: ToiOptions,
) -> ToiResult {
    match (a, b) {
        (Shape::Sphere(p), Shape::Sphere(q)) => {
            sphere_pair((a, p), sweep_a, (b, q), sweep_b, &options)
        }
        (Shape::Plane { .. }, _) | (_, Shape::Plane { .. }) => {
            plane_pair(a, sweep_a, b, sweep_b, &options)
        }
        (Shape::Box { .. } | Shape::Convex(_), Shape::Box { .. } | Shape::Convex(_)) => {
            polytope_pair(a, sweep_a, b, sweep_b, &options)
        }
        _ => general(a, sweep_a, b, sweep_b, &options),
    }
}

/// Every pair and every input: validation, the closed forms on checked sweeps, then
/// conservative advancement.
#[inline(never)]
fn general(
    a: &Shape,
    sweep_a: &Sweep,
    b: &Shape,
    sweep_b: &Sweep,
    options: &ToiOptions,
) -> ToiResult {
    let (ca, ra) = Core::of(a);
    let (cb, rb) = Core::of(b);
    // A plane does not move: its sweep is not read, so not checked.
    let checked = |core: &Core, sweep: &Sweep| match core {
        Core::Plane { .. } => Some(Sweep::still(Pose::IDENTITY)),
        _ => sweep.checked(),
    };
    let (Some(sa), Some(sb)) = (checked(&ca, sweep_a), checked(&cb, sweep_b)) else {
        return ToiResult::invalid();
    };
    let slop_ok = options
        .linear_slop
        .is_none_or(|s| s.is_finite() && s >= 0.0);
    let radii = ra.is_finite() && rb.is_finite();
    if !ca.is_finite() || !cb.is_finite() || !radii || !options.t_max.is_finite() || !slop_ok {
        return ToiResult::invalid();
    }
    if sa.rotation == Vec3::ZERO && sb.rotation == Vec3::ZERO {
        match (ca, cb) {
            (Core::Plane { normal, offset }, _) => {
                return plane_cast(normal, offset, &cb, rb, &sb, options, false)
            }
            (_, Core::Plane { normal, offset }) => {
                return plane_cast(normal, offset, &ca, ra, &sa, options, true)
            }
            (Core::Point(p), Core::Point(q)) => {
                return sphere_sphere(p, ra, q, rb, &sa, &sb, options)
            }
            _ => {}
        }
    }
    let a = Body {
        core: ca,
        radius: ra,
        sweep: sa,
    };
    let b = Body {
        core: cb,
        radius: rb,
        sweep: sb,
    };
    // The distance pairs take the lower rank first.
    if ca.rank() > cb.rank() {
        let mut r = advance(&b, &a, options);
        r.normal = -r.normal;
        return r;
    }
    advance(&a, &b, options)
}

/// Two polytopes (boxes or convex polytopes) from the top: on input that [`general`]
/// would pass through its checks unchanged ([`plain_pair`]; a polytope's vertices are
/// checked when it is built, a box's half extents are summed into the check) the
/// advancement straight away, by GJK ray casting for a translation; anything else
/// (invalid input included) the general path, which answers the same.
#[inline(never)]
fn polytope_pair(a: &Shape, sa: &Sweep, b: &Shape, sb: &Sweep, options: &ToiOptions) -> ToiResult {
    let (ca, _) = Core::of(a);
    let (cb, _) = Core::of(b);
    let half = |core: &Core| match *core {
        Core::Box(h) => Vec3A::from(h),
        _ => Vec3A::ZERO,
    };
    let slop = options.linear_slop.unwrap_or(0.0);
    let numbers = half(&ca) + half(&cb) + Vec3A::new(0.0, 0.0, options.t_max + slop);
    if !(plain_pair(sa, sb, numbers) && slop >= 0.0) {
        return general(a, sa, b, sb, options);
    }
    let body = |core, sweep: &Sweep| Body {
        core,
        radius: 0.0,
        sweep: *sweep,
    };
    // The distance pairs take the lower rank first.
    if ca.rank() > cb.rank() {
        let mut r = advance(&body(cb, sb), &body(ca, sa), options);
        r.normal = -r.normal;
        return r;
    }
    advance(&body(ca, sa), &body(cb, sb), options)
}

/// A plane against a shape that is not a plane from the top: on input that [`general`]
/// would pass through its checks unchanged — every number finite, the shape's sweep not
/// turning, its start rotation unit to f32 precision ([`plain`]; the plane's sweep is not
/// read) — the closed form, with one branch for all of the checks; anything else
/// (invalid input and plane against plane included) the general path, which answers the
/// same for these.
#[inline(never)]
fn plane_pair(a: &Shape, sa: &Sweep, b: &Shape, sb: &Sweep, options: &ToiOptions) -> ToiResult {
    let flip = matches!(b, Shape::Plane { .. });
    let (plane, other, sweep) = if flip { (b, a, sa) } else { (a, b, sb) };
    let Shape::Plane { normal, offset } = plane else {
        return general(a, sa, b, sb, options);
    };
    // One arm per shape so that each closed form is compiled for its core.
    let v = Vec3A::from;
    let plane = (*normal, *offset);
    let pair = (a, sa, b, sb);
    match other {
        Shape::Sphere(s) => plane_core(
            pair,
            plane,
            Core::Point(s.center),
            s.radius,
            v(s.center),
            sweep,
            options,
            flip,
        ),
        Shape::Capsule(c) => plane_core(
            pair,
            plane,
            Core::Segment(c.a, c.b),
            c.radius,
            v(c.a) + v(c.b),
            sweep,
            options,
            flip,
        ),
        Shape::Box { half_extents } => plane_core(
            pair,
            plane,
            Core::Box(*half_extents),
            0.0,
            v(*half_extents),
            sweep,
            options,
            flip,
        ),
        Shape::Convex(c) => plane_core(
            pair,
            plane,
            Core::Convex(c),
            0.0,
            Vec3A::ZERO,
            sweep,
            options,
            flip,
        ),
        Shape::Plane { .. } => general(a, sa, b, sb, options),
    }
}

/// [`plane_pair`] on a known core, whose `numbers` are summed into the checks.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn plane_core(
    (a, sa, b, sb): (&Shape, &Sweep, &Shape, &Sweep),
    (normal, offset): (Vec3, f32),
    core: Core,
    radius: f32,
    numbers: Vec3A,
    sweep: &Sweep,
    options: &ToiOptions,
    flip: bool,
) -> ToiResult {
    let slop = options.linear_slop.unwrap_or(0.0);
    let numbers = numbers + Vec3A::from(normal) + Vec3A::new(offset + options.t_max, radius, slop);
    if !(plain(sweep, numbers) && slop >= 0.0) {
        return general(a, sa, b, sb, options);
    }
    plane_cast(normal, offset, &core, radius, sweep, options, flip)
}

/// Whether [`Sweep::checked`] returns the sweep unchanged, it does not turn, and every
/// number of it and of `extra` is finite, in one comparison (see [`plain_pair`]).
#[inline(always)]
fn plain(s: &Sweep, extra: Vec3A) -> bool {
    let v = Vec3A::from;
    let sum = v(s.local_center) + v(s.start.translation) + v(s.translation) + extra;
    let zeros = sum * Vec3A::ZERO + Vec3A::splat(turn(s.rotation));
    zeros.cmpeq(Vec3A::ZERO).all() & unit(s.start.rotation)
}

/// Unit to f32 precision: what [`Sweep::checked`] leaves as it is.
#[inline(always)]
fn unit(q: Quat) -> bool {
    (q.length_squared() - 1.0).abs() <= 4.0 * f32::EPSILON
}

/// Whether [`Sweep::checked`] returns both sweeps unchanged, neither turns, and every
/// number of both and of `extra` is finite, in one comparison: the sum of finite numbers
/// is finite unless it overflows (then the general path is taken, which answers the
/// same), and of anything else NaN or ∞, so `sum · 0` is zero exactly when all are
/// finite; a turn adds its magnitude, which only zero keeps at zero.
#[inline(always)]
fn plain_pair(sa: &Sweep, sb: &Sweep, extra: Vec3A) -> bool {
    let v = Vec3A::from;
    let sum = v(sa.local_center)
        + v(sa.start.translation)
        + v(sa.translation)
        + v(sb.local_center)
        + v(sb.start.translation)
        + v(sb.translation)
        + extra;
    let turns = Vec3A::splat(turn(sa.rotation) + turn(sb.rotation));
    let zeros = sum * Vec3A::ZERO + turns;
    zeros.cmpeq(Vec3A::ZERO).all() & units(sa.start.rotation, sb.start.rotation)
}

/// The size of a turn, zero exactly when it is zero (NaN for a NaN), read one coordinate
/// at a time: the turn is the one field of a sweep that lies across two 16-byte stores
/// of a freshly written sweep (see [`Sweep`]), which one wide load would wait on.
#[inline(always)]
fn turn(r: Vec3) -> f32 {
    r.x.abs() + r.y.abs() + r.z.abs()
}

/// [`unit`] of two rotations at once: both squared lengths summed in the order of
/// `Quat::length_squared` (`(x² + z²) + (y² + w²)`), so the answer is the same.
#[inline(always)]
fn units(p: Quat, q: Quat) -> bool {
    let (m, n) = (Vec4::from(p) * Vec4::from(p), Vec4::from(q) * Vec4::from(q));
    // Lanes: x²+z² of p, of q, y²+w² of p, of q.
    let pairs = Vec4::new(m.x, n.x, m.y, n.y) + Vec4::new(m.z, n.z, m.w, n.w);
    let lengths = pairs + pairs.zwxy();
    let off = (lengths - Vec4::ONE)
        .abs()
        .cmple(Vec4::splat(4.0 * f32::EPSILON));
    off.bitmask() & 0b11 == 0b11
}

/// Sphere–sphere by translation (after the general path's checks): [`point_point`] on
/// the centres.
fn sphere_sphere(
    p: Vec3,
    ra: f32,
    q: Vec3,
    rb: f32,
    sa: &Sweep,
    sb: &Sweep,
    options: &ToiOptions,
) -> ToiResult {
    let slop = options
        .linear_slop
        .unwrap_or_else(|| default_slop(ra, rb, Some(sa), sb));
    let (pa, pb) = (place(&sa.start, p), place(&sb.start, q));
    let (va, vb) = (sa.translation.into(), sb.translation.into());
    spheres_placed(pa.into(), ra, pb.into(), rb, va, vb, slop, options.t_max)
}

/// Sphere–sphere from the top: on input that [`general`] would pass through its checks
/// unchanged ([`plain_pair`]) the closed form, with the slop rule worked out for two
/// finite radii; anything else (invalid input included) the general path, which answers
/// the same.
#[inline(never)]
fn sphere_pair(
    (a, p): (&Shape, &Sphere),
    sa: &Sweep,
    (b, q): (&Shape, &Sphere),
    sb: &Sweep,
    options: &ToiOptions,
) -> ToiResult {
    let given = options.linear_slop;
    let slop = given.unwrap_or(0.0);
    let (ra, rb) = (p.radius, q.radius);
    let (ca, cb) = (Vec3A::from(p.center), Vec3A::from(q.center));
    if !(plain_pair(sa, sb, ca + cb + Vec3A::new(ra, rb, options.t_max + slop)) && slop >= 0.0) {
        return general(a, sa, b, sb, options);
    }
    let (va, vb) = (Vec3A::from(sa.translation), Vec3A::from(sb.translation));
    let slop = match given {
        Some(s) => s,
        // `default_slop` on two positive radii, whose fraction of the smaller radius is
        // almost always above the floor of a few ulps of the coordinates. The floor and
        // a zero radius branch to the general path (which answers the same) instead of
        // being folded in by `max`: the cast's chain of square roots and divisions then
        // starts from the radii, not from the sweeps' reach.
        None => {
            let size = if rb < ra { rb } else { ra };
            let slop = DEFAULT_SLOP_FRACTION * size;
            let reach = reach(sa).max(reach(sb)).max_element();
            let magnitude = at_least(at_least(reach, size), f32::MIN_POSITIVE);
            let floor = 32.0 * f32::EPSILON * magnitude;
            if !(size > 0.0) || floor > slop {
                return general(a, sa, b, sb, options);
            }
            slop
        }
    };
    // Centred spheres (the usual case) skip both rotations at once.
    let (pa, pb) = if (ca.cmpeq(Vec3A::ZERO) & cb.cmpeq(Vec3A::ZERO)).all() {
        (sa.start.translation, sb.start.translation)
    } else {
        (place(&sa.start, p.center), place(&sb.start, q.center))
    };
    spheres_placed(pa.into(), ra, pb.into(), rb, va, vb, slop, options.t_max)
}

/// Sphere–sphere on placed centres moving by `va` and `vb`, with the slop worked out.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn spheres_placed(
    pa: Vec3A,
    ra: f32,
    pb: Vec3A,
    rb: f32,
    va: Vec3A,
    vb: Vec3A,
    slop: f32,
    t_max: f32,
) -> ToiResult {
    let cast = PointCast {
        start: pb - pa,
        velocity: vb - va,
        target: at_least(slop, ra + rb - slop),
        tolerance: 0.25 * slop,
        t_max: t_max.clamp(0.0, 1.0),
    };
    let (state, t, gap) = point_point(&cast).unwrap_or((
        ToiState::Separated,
        cast.t_max,
        cast.start + cast.velocity * cast.t_max,
    ));
    let length = gap.length();
    let normal = if length > 0.0 {
        gap / length
    } else {
        Vec3A::ZERO
    };
    let centre = pa + va * t;
    ToiResult {
        state,
        t,
        point: (centre + normal * (0.5 * (length + ra - rb))).into(),
        normal: normal.into(),
        distance: length - ra - rb,
        iterations: 1,
    }
}

impl ToiResult {
    fn invalid() -> ToiResult {
        ToiResult {
            state: ToiState::Failed(ToiFailure::InvalidInput),
            t: 0.0,
            point: Vec3::ZERO,
            normal: Vec3::ZERO,
            distance: 0.0,
            iterations: 0,
        }
    }
}

/// One side of the query: core, radius and (checked) motion.
struct Body<'a> {
    core: Core<'a>,
    radius: f32,
    sweep: Sweep,
}

impl Body<'_> {
    /// The rotation matrix and translation at `t` (at 0 the start pose as given).
    #[inline]
    fn frame(&self, t: f32) -> (Mat3, Vec3) {
        let pose = if t == 0.0 {
            self.sweep.start
        } else {
            self.sweep.pose_at(t)
        };
        (Mat3::from_quat(pose.rotation), pose.translation)
    }
}

/// Conservative advancement with `a.core.rank() <= b.core.rank()`. Distances run in a's
/// frame at each time (for a translation, one frame: rotations are constant and b's
/// position in a's frame moves along a line).
fn advance(a: &Body, b: &Body, options: &ToiOptions) -> ToiResult {
    let t_max = options.t_max.clamp(0.0, 1.0);
    let (ca, cb) = (&a.core, &b.core);
    let (ea, eb) = (ca.extent(), cb.extent());
    let slop = options.linear_slop.unwrap_or_else(|| {
        let (za, zb) = (slop_size(ca, ea, a.radius), slop_size(cb, eb, b.radius));
        default_slop(za, zb, Some(&a.sweep), &b.sweep)
    });
    let total_radius = a.radius + b.radius;
    let target = slop.max(total_radius - slop);
    let tolerance = 0.25 * slop;
    let gjk_tol = GJK_TOLERANCE * (ea + eb);
    let linear = a.sweep.rotation == Vec3::ZERO && b.sweep.rotation == Vec3::ZERO;
    let (reach_a, reach_b) = if linear {
        (0.0, 0.0)
    } else {
        (
            ca.reach_from(a.sweep.local_center),
            cb.reach_from(b.sweep.local_center),
        )
    };
    let relative = b.sweep.translation - a.sweep.translation;

    let mut t = 0.0f32;
    let mut hint = Vec3::ZERO;
    let mut iterations = 0;
    if linear && uses_gjk(ca, cb) {
        match cast_translation(a, b, target, tolerance, t_max, options.max_iterations) {
            Ok(done) => return done,
            // Measured, and continued if need be, on the exact distance.
            Err(stop) => (t, iterations, hint) = stop,
        }
    }

    // a's frame at t = 0, and b placed in it; updated per step when turning.
    let (mut rot_a, mut pos_a) = a.frame(0.0);
    let (rot_b, pos_b) = b.frame(0.0);
    let mut rotation = rot_a.transpose() * rot_b;
    let start_translation = rot_a.transpose() * (pos_b - pos_a);
    let local_relative = rot_a.transpose() * relative;
    let start_a = pos_a;
    let mut translation = start_translation;
    if linear {
        translation = start_translation + local_relative * t;
        pos_a = start_a + a.sweep.translation * t;
    }

    let finish = |state, t: f32, d: &CoreDistance, rot_a: Mat3, pos_a: Vec3, iterations| {
        let w = d.moved(rot_a, pos_a);
        ToiResult {
            state,
            t,
            point: 0.5 * (w.point_a + w.normal * a.radius + w.point_b - w.normal * b.radius),
            normal: w.normal,
            distance: d.distance - total_radius,
            iterations,
        }
    };

    loop {
        let d = local_core_distance(ca, cb, rotation, translation, hint, gjk_tol);
        iterations += 1;
        let below = d.overlap || d.distance < target - tolerance;
        if below && t == 0.0 {
            return finish(ToiState::Overlapping, 0.0, &d, rot_a, pos_a, iterations);
        }
        if below {
            let state = ToiState::Failed(ToiFailure::Numerical);
            return finish(state, t, &d, rot_a, pos_a, iterations);
        }
        if d.distance <= target + tolerance {
            return finish(ToiState::Hit, t, &d, rot_a, pos_a, iterations);
        }
        let n = d.normal;
        let mut rate = -n.dot(if linear {
            local_relative
        } else {
            rot_a.transpose() * relative
        });
        if !linear {
            let world_n = rot_a * n;
            rate += world_n.cross(a.sweep.rotation).length() * reach_a
                + world_n.cross(b.sweep.rotation).length() * reach_b;
        }
        // Also false for NaN: no approach along n, so none at all.
        if !(rate > 0.0) {
            return finish(ToiState::Separated, t_max, &d, rot_a, pos_a, iterations);
        }
        let next = t + (d.distance - target) / rate;
        if !(next < t_max) {
            return finish(ToiState::Separated, t_max, &d, rot_a, pos_a, iterations);
        }
        // A step below f32's resolution of t would repeat this one forever.
        if next <= t {
            return finish(ToiState::Hit, t, &d, rot_a, pos_a, iterations);
        }
        if iterations >= options.max_iterations {
            let state = ToiState::Failed(ToiFailure::OutOfIterations);
            return finish(state, t, &d, rot_a, pos_a, iterations);
        }
        t = next;
        if linear {
            translation = start_translation + local_relative * t;
            pos_a = start_a + a.sweep.translation * t;
            hint = n;
        } else {
            let world_hint = rot_a * n;
            let (ra, pa) = a.frame(t);
            let (rb, pb) = b.frame(t);
            rot_a = ra;
            pos_a = pa;
            rotation = ra.transpose() * rb;
            translation = ra.transpose() * (pb - pa);
            hint = ra.transpose() * world_hint;
        }
    }
}

/// A translation of a pair that goes through GJK, by GJK ray casting in a's frame: the
/// answer on a hit or a miss, else where the cast stopped (time, support points taken
/// and the normal there, in a's frame) for the stepping on the exact distance to go on
/// from. Box and polytope cores get their own support maps.
fn cast_translation(
    a: &Body,
    b: &Body,
    target: f32,
    tolerance: f32,
    t_max: f32,
    max_iterations: u32,
) -> Result<ToiResult, (f32, u32, Vec3)> {
    let (sa, sb) = (&a.sweep, &b.sweep);
    let rot_a = Mat3A::from_quat(sa.start.rotation);
    let inverse = rot_a.transpose();
    let rotation = inverse * Mat3A::from_quat(sb.start.rotation);
    let translation = inverse * Vec3A::from(sb.start.translation - sa.start.translation);
    let r = inverse * Vec3A::from(sb.translation - sa.translation);
    macro_rules! run {
        ($a:expr, $b:expr) => {
            gjk_cast(
                &$a,
                &Placed::new($b, rotation, translation),
                r,
                target,
                tolerance,
                t_max,
                -r,
                max_iterations,
            )
        };
    }
    let cast = match (a.core, b.core) {
        (Core::Box(p), Core::Box(q)) => run!(BoxCore(p.into()), BoxCore(q.into())),
        (Core::Box(p), Core::Convex(q)) => run!(BoxCore(p.into()), q),
        (Core::Convex(p), Core::Convex(q)) => run!(p, q),
        (ca, cb) => run!(ca, cb),
    };
    let gap = cast.point_b - cast.point_a;
    let length = gap.length();
    let apart = length > 0.0;
    let normal = if apart { gap / length } else { Vec3A::ZERO };
    let state = match cast.end {
        CastEnd::Hit => ToiState::Hit,
        CastEnd::Miss => ToiState::Separated,
        CastEnd::AtStart | CastEnd::Stalled => {
            return Err((cast.t, cast.iterations, normal.into()));
        }
    };
    let t = if state == ToiState::Hit {
        cast.t
    } else {
        t_max
    };
    let at_a = Vec3A::from(sa.start.translation) + Vec3A::from(sa.translation) * cast.t;
    let world_normal = rot_a * normal;
    let middle = 0.5 * (cast.point_a + cast.point_b);
    Ok(ToiResult {
        state,
        t,
        point: (rot_a * middle + at_a + world_normal * (0.5 * (a.radius - b.radius))).into(),
        normal: world_normal.into(),
        distance: if apart { length } else { 0.0 } - (a.radius + b.radius),
        iterations: cast.iterations,
    })
}

/// A translated core against a static plane in closed form: the core's deepest point
/// does not change without rotation, so its height falls linearly. `flip` when the plane
/// is shape b (the normal then points from the core to the plane).
#[inline(always)]
fn plane_cast(
    normal: Vec3,
    offset: f32,
    core: &Core,
    radius: f32,
    sweep: &Sweep,
    options: &ToiOptions,
    flip: bool,
) -> ToiResult {
    let pose = sweep.start;
    let (deepest, extent) = match *core {
        Core::Point(p) => (place(&pose, p), 0.0),
        // Both ends at the same height: the middle, as the distance query answers.
        Core::Segment(p, q) => {
            let extent = p.distance(q);
            let (p, q) = (pose.transform_point(p), pose.transform_point(q));
            let (hp, hq) = (normal.dot(p), normal.dot(q));
            let deepest = if hp == hq {
                0.5 * (p + q)
            } else if hp < hq {
                p
            } else {
                q
            };
            (deepest, extent)
        }
        _ => {
            let d = pose.rotation.inverse() * -normal;
            // A box's support inline (the same as `Core::support`'s).
            let support = match *core {
                Core::Box(h) => Vec3::select(d.cmpge(Vec3::ZERO), h, -h),
                _ => core.support(d),
            };
            (pose.transform_point(support), core.extent())
        }
    };
    // `default_slop` against a plane, which has no size and does not move.
    let slop = options.linear_slop.unwrap_or_else(|| {
        let size = slop_size(core, extent, radius);
        let size = if size > 0.0 && size < f32::INFINITY {
            size
        } else {
            0.0
        };
        let magnitude = at_least(
            at_least(reach(sweep).max_element(), size),
            f32::MIN_POSITIVE,
        );
        at_least(
            DEFAULT_SLOP_FRACTION * size,
            32.0 * f32::EPSILON * magnitude,
        )
    });
    let target = at_least(slop, radius - slop);
    let tolerance = 0.25 * slop;
    let t_max = options.t_max.clamp(0.0, 1.0);
    let height = normal.dot(deepest) - offset;
    let (state, t, height) = if height < target - tolerance {
        (ToiState::Overlapping, 0.0, height)
    } else if height <= target + tolerance {
        (ToiState::Hit, 0.0, height)
    } else {
        let rate = -normal.dot(sweep.translation);
        let t = (height - target) / rate;
        // Also false for NaN (no approach).
        if !(rate > 0.0) || !(t <= t_max) {
            (ToiState::Separated, t_max, height - rate * t_max)
        } else {
            (ToiState::Hit, t, target)
        }
    };
    let core_point = deepest + sweep.translation * t;
    let sign = if flip { -1.0 } else { 1.0 };
    ToiResult {
        state,
        t,
        point: core_point - normal * (0.5 * (height + radius)),
        normal: normal * sign,
        distance: height - radius,
        iterations: 1,
    }
}

/// `pose` applied to `p`; a point at the local origin (a sphere's usual centre) skips
/// the rotation, which would add exact zeros.
#[inline]
fn place(pose: &Pose, p: Vec3) -> Vec3 {
    if Vec3A::from(p).cmpeq(Vec3A::ZERO).all() {
        pose.translation
    } else {
        pose.transform_point(p)
    }
}

/// A point moving along a line relative to another: [`point_point`]'s input.
struct PointCast {
    start: Vec3A,
    velocity: Vec3A,
    target: f32,
    tolerance: f32,
    t_max: f32,
}

/// Sphere–sphere by translation in closed form: the first root of
/// `|start + velocity t| = target`. Returns the state, time and the offset between the
/// centres then, or `None` when the spheres stay apart.
fn point_point(c: &PointCast) -> Option<(ToiState, f32, Vec3A)> {
    let d0_squared = c.start.length_squared();
    let (low, high) = (c.target - c.tolerance, c.target + c.tolerance);
    if d0_squared < low * low {
        return Some((ToiState::Overlapping, 0.0, c.start));
    }
    if d0_squared <= high * high {
        return Some((ToiState::Hit, 0.0, c.start));
    }
    // |s + v t|² = target²: a t² + 2 h t + k = 0 with h < 0 when approaching.
    let a = c.velocity.length_squared();
    let h = c.start.dot(c.velocity);
    let k = d0_squared - c.target * c.target;
    let disc = h * h - a * k;
    if !(h < 0.0) || !(disc >= 0.0) {
        return None;
    }
    // The smaller root without cancellation: k / (-h + sqrt(disc)).
    let t = k / (-h + disc.sqrt());
    if !(t <= c.t_max) {
        return None;
    }
    Some((ToiState::Hit, t, c.start + c.velocity * t))
}

/// The size the slop rule takes of a core: half its extent plus its radius; a plane has
/// none (infinite, so the other shape's counts).
#[inline]
fn slop_size(core: &Core, extent: f32, radius: f32) -> f32 {
    match core {
        Core::Plane { .. } => f32::INFINITY,
        _ => 0.5 * extent + radius,
    }
}

/// [`DEFAULT_SLOP_FRACTION`] of the smaller of two [`slop_size`]s, at least a few f32
/// ulps of the coordinates the sweeps reach (`sb` alone against a plane, which stays
/// at the origin).
#[inline]
fn default_slop(za: f32, zb: f32, sa: Option<&Sweep>, sb: &Sweep) -> f32 {
    let (smaller, larger) = if zb < za { (zb, za) } else { (za, zb) };
    // `x < ∞` is `is_finite` for a positive x, in one comparison.
    let size = if smaller > 0.0 && smaller < f32::INFINITY {
        smaller
    } else if larger.abs() < f32::INFINITY {
        // A point: its partner's size.
        larger
    } else {
        0.0
    };
    let mut reach = reach(sb);
    if let Some(sa) = sa {
        reach = reach.max(self::reach(sa));
    }
    let magnitude = at_least(reach.max_element(), size);
    at_least(
        DEFAULT_SLOP_FRACTION * size,
        32.0 * f32::EPSILON * at_least(magnitude, f32::MIN_POSITIVE),
    )
}

/// Bounds every coordinate the sweep reaches, per axis (the slop rule's magnitude).
#[inline(always)]
fn reach(s: &Sweep) -> Vec3A {
    Vec3A::from(s.start.translation).abs() + Vec3A::from(s.translation).abs()
}

/// The larger of `a` and `b`, `a` when `b` is NaN: `f32::max` in one comparison where
/// `a` is a number.
#[inline(always)]
fn at_least(a: f32, b: f32) -> f32 {
    if b > a {
        b
    } else {
        a
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::offset_of;

    #[test]
    fn sweep_translations_sit_on_16_byte_boundaries() {
        // What `Sweep`'s `repr(C)` field order is for (see its definition).
        let start = offset_of!(Sweep, start) + offset_of!(Pose, translation);
        assert_eq!(start % 16, 0);
        assert_eq!(offset_of!(Sweep, translation) % 16, 0);
        assert_eq!(std::mem::align_of::<Sweep>(), 16);
    }
}
