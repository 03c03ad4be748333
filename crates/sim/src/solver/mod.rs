//! The contact solver: soft-step sequential impulses (the scheme of Box2D v3, here in
//! 3D).
//!
//! Why soft step rather than plain sequential impulses with Baumgarte or split
//! impulses: contacts are found once per step and then solved over several substeps,
//! each with one biased iteration and one relaxation iteration. The contact is a
//! damped spring (stiffness `hertz`, `damping_ratio`) expressed as a mass and impulse
//! scale, so stiffness does not depend on the iteration count and the push-out of
//! overlap never adds energy: the relaxation pass removes the bias velocity before it
//! becomes motion. Substeps give most of the stiffness of a smaller time step at the
//! cost of one narrow phase per step. Separation is tracked inside a step by moving the
//! contact anchors with their bodies, so a tall stack converges without recomputing
//! manifolds. A body under one more than ten times heavier acts heavier in that contact
//! ([`MassClamp`]), so heavy-on-light piles rest instead of sinking.
//!
//! Per step: `prepare` (anchors, effective masses, warm-start impulses matched by
//! feature id, and the colouring into SIMD chunks of [`wide`]), then per substep
//! `warm_start`, `solve(bias)`, positions, `solve(relax)`, and finally `finish`
//! (restitution and storing impulses for the next step). The scalar code below is the
//! reference the wide chunks mirror row for row, and solves the constraints that find
//! no colour.

use crate::body::{Body, BodyState};
use crate::contacts::{CachedFriction, CachedImpulse, ContactPair};
use crate::pipeline::Effects;
use glam::{Mat3A, Vec3, Vec3A};
use impact_narrow::contact::Shape;

mod wide;

/// The most a contact lets a body weigh on one below it, as a multiple of the lower
/// body's mass (see [`MassClamp`]).
const MAX_MASS_RATIO: f32 = 10.0;

/// Relative normal speed below which restitution applies, m/s (as Box2D: slower
/// impacts stick instead of jittering).
const RESTITUTION_THRESHOLD: f32 = 1.0;

/// One contact point's non-penetration row, kept small: the solver streams every
/// point through memory a dozen times per step, and that traffic, not arithmetic, is
/// what it waits on. The angular impulse directions `I⁻¹ (r × n)` are recomputed per
/// pass.
#[derive(Clone, Copy, Debug, Default)]
struct Point {
    /// Anchors from each body's centre of mass, world frame, fixed for the step.
    ra: Vec3A,
    rb: Vec3A,
    /// Separation minus the anchors' offset along the normal, so that the current
    /// separation is `n · (dpb - dpa) + rb · (dqb⁻¹ n) - ra · (dqa⁻¹ n) +
    /// adjusted_separation`.
    adjusted_separation: f32,
    normal_mass: f32,
    normal_impulse: f32,
    /// Distance from the manifold's friction centre: how much twist this point's normal
    /// force can resist.
    twist_arm: f32,
    /// Largest normal impulse of the step: restitution applies only where the contact
    /// actually pushed.
    max_normal_impulse: f32,
    /// Normal velocity before solving, for restitution.
    relative_velocity: f32,
}

/// Friction of one manifold, as rapier's default model does it: one 2D Coulomb row at
/// the centre of the points, limited by the friction coefficient times the manifold's
/// total normal impulse, and one twist row about the normal, limited by the normal
/// impulses times their distances from the centre.
///
/// Why not one cone per point: three rows per manifold instead of eight for the same
/// sticking and sliding of a face contact (the solver is a fifth faster on the 5,050-box
/// pyramid), and the total limit does not let one unloaded corner slip while its
/// neighbours grip.
#[derive(Clone, Copy, Debug, Default)]
struct Friction {
    /// Anchors of the friction centre from each body's centre of mass.
    ra: Vec3A,
    rb: Vec3A,
    tangent_mass: [f32; 2],
    tangent_impulse: [f32; 2],
    twist_mass: f32,
    twist_impulse: f32,
}

/// Rolling resistance of one manifold (Box2D v3's `rollingResistance`, in 3D): a 2D
/// angular row about the two tangents opposing the bodies' relative angular velocity
/// across the normal, its impulse within a circle of `resistance` times the manifold's
/// total normal impulse. Spin about the normal is the twist row's.
///
/// Why an angular row and not a force at the contact: a ball rolling without slipping
/// has no sliding velocity for friction to act on, so only a torque slows it, and one
/// proportional to the load (Box2D's and MuJoCo's rolling friction) stops it in a
/// distance that grows with the square of its speed.
#[derive(Clone, Copy, Debug, Default)]
struct Rolling {
    /// The coefficient times the larger rolling radius of the two bodies, metres; zero
    /// leaves the row out.
    resistance: f32,
    mass: [f32; 2],
    impulse: [f32; 2],
}

impl Rolling {
    /// The row of a contact with `resistance` between bodies of inverse inertias `ia`,
    /// `ib` about the tangents `t`.
    fn new(resistance: f32, ia: &Mat3A, ib: &Mat3A, t: [Vec3A; 2]) -> Rolling {
        let mass = t.map(|t| {
            let k = t.dot(*ia * t) + t.dot(*ib * t);
            if k > 0.0 {
                1.0 / k
            } else {
                0.0
            }
        });
        Rolling {
            resistance,
            mass,
            impulse: [0.0; 2],
        }
    }
}

/// The radius about which a shape rolls: a ball's or capsule's; flat-faced shapes (and
/// shapes without a rounding radius) have none, so they never feel rolling resistance.
#[inline]
fn rolling_radius(shape: &Shape) -> f32 {
    match shape {
        Shape::Sphere(s) => s.radius,
        Shape::Capsule(c) => c.radius,
        _ => 0.0,
    }
}

#[derive(Clone, Copy, Debug)]
struct Constraint {
    a: u32,
    b: u32,
    /// Index of the contact pair the impulses go back to.
    contact: u32,
    normal: Vec3A,
    tangents: [Vec3A; 2],
    inv_mass: [f32; 2],
    /// What the bodies' inverse masses and inertias are multiplied by in this contact
    /// (see [`MassClamp`]); `inv_mass` already is.
    scale: [f32; 2],
    /// Whether one body is static (or asleep): such contacts are made twice as stiff,
    /// as Box2D does, since nothing on the other side gives way.
    fixed: bool,
    count: u8,
    points: [Point; 4],
    friction: Friction,
    /// The pair's friction coefficient and restitution (see [`Materials`]).
    mu: f32,
    restitution: f32,
    /// The normal impulse applied over the step so far (see `ContactPair::step_impulse`).
    step_impulse: f32,
    rolling: Rolling,
}

impl Constraint {
    /// The bodies' inverse inertias, world frame, as this contact sees them.
    #[inline(always)]
    fn inertia(&self, states: &[BodyState]) -> (Mat3A, Mat3A) {
        (
            states[self.a as usize].inv_i * self.scale[0],
            states[self.b as usize].inv_i * self.scale[1],
        )
    }
}

/// Heavy on light: in a contact where a body lies under one more than
/// [`MAX_MASS_RATIO`] times heavier, the lower body's inverse mass and inertia are cut
/// until the ratio is that (a local, bounded form of shock propagation: the body below
/// acts heavier towards what it carries).
///
/// Why: a soft contact is a spring of stiffness `m ω²` with `m` the pair's effective
/// mass, the light body's, while it carries the heavy one's weight `M g`; it rests
/// compressed by `(M / m) g / ω²`, 28 cm at 1:1,000 with the default 30 Hz, and one
/// Gauss–Seidel pass per substep cannot move a heavy body through a light one, so more
/// stiffness makes it bounce instead. With the ratio clamped at `R` every contact of a
/// chain rests within `(1 + R) g / ω²` (3 mm at `R = 10`), the ground contact under the
/// light body included, and the pass converges as for a 1:`R` stack. The price:
/// momentum is not conserved in such a contact (the lower body takes less of the push,
/// so the ground under it carries less than the whole weight above), which is
/// dissipative and affects only pairs already above the ratio. Measured against the
/// other candidates in `docs/heavy-on-light.md`.
#[derive(Clone, Copy, Debug, Default)]
struct MassClamp {
    /// Against gravity, unit length; zero without gravity, and then no body is below
    /// another.
    up: Vec3A,
}

impl MassClamp {
    /// Factors on the inverse masses (and inertias) of bodies `a` and `b` in a contact
    /// whose normal `n` points from a to b.
    #[inline]
    fn scales(self, inv_mass: [f32; 2], n: Vec3A) -> [f32; 2] {
        let [ia, ib] = inv_mass;
        let up = n.dot(self.up);
        // How much b lies above a: fully from 60° off the vertical up, fading to nothing
        // at the horizontal. Continuous, since warm starting carries each contact's
        // impulse into the next step: a cut that switched off at once would hand the
        // impulse that held a heavy body to the light one alone (a 0.4 kg k-DOP under a
        // 67 kg capsule, launched at 28 m/s).
        let above = (2.0 * up).clamp(-1.0, 1.0);
        // Static and sleeping bodies (zero inverse mass) never give way anyway.
        let cut = |light: f32, heavy: f32, w: f32| {
            if w > 0.0 && heavy > 0.0 && light > MAX_MASS_RATIO * heavy {
                1.0 - w + w * (MAX_MASS_RATIO * heavy / light)
            } else {
                1.0
            }
        };
        [cut(ia, ib, above), cut(ib, ia, -above)]
    }
}

/// The effects' friction and restitution, and how a pair's coefficients come from its
/// bodies: a body's own value replaces the effect's, then friction is the geometric mean
/// `sqrt(a b)` (a frictionless body slides on anything, as Box2D and rapier's default
/// do) and restitution the larger of the two (a bouncy ball bounces on a dead floor).
/// Without the effect there is no friction (or bounce) at all, whatever the bodies say.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Materials {
    pub friction: Option<f32>,
    pub restitution: Option<f32>,
    /// The rolling resistance coefficient, if the effect is on and above zero.
    pub rolling: Option<f32>,
    /// Whether any body has ever had its own coefficient: if not, a pair's are the
    /// effects' and no body is read (a cache miss per lane in a large world).
    pub per_body: bool,
}

impl Materials {
    /// The pair's friction coefficient and restitution (0 where the effect is off).
    #[inline]
    pub(crate) fn pair(self, a: &Body, b: &Body) -> (f32, f32) {
        if !self.per_body {
            return (
                self.friction.unwrap_or(0.0),
                self.restitution.unwrap_or(0.0),
            );
        }
        let friction = self.friction.map_or(0.0, |mu| {
            let (fa, fb) = (a.friction.unwrap_or(mu), b.friction.unwrap_or(mu));
            // Equal coefficients combine to themselves bit for bit.
            if fa == fb {
                fa
            } else {
                (fa * fb).sqrt()
            }
        });
        let restitution = self.restitution.map_or(0.0, |e| {
            a.restitution.unwrap_or(e).max(b.restitution.unwrap_or(e))
        });
        (friction, restitution)
    }

    /// The pair's rolling resistance: the larger coefficient of the two (a body's own
    /// in place of the effect's) times the larger rolling radius, as Box2D takes both
    /// (a ball on a box rolls on its own radius). 0 without the effect.
    #[inline]
    pub(crate) fn rolling(self, a: &Body, b: &Body) -> f32 {
        self.rolling.map_or(0.0, |c| {
            let c = if self.per_body {
                a.rolling_resistance
                    .unwrap_or(c)
                    .max(b.rolling_resistance.unwrap_or(c))
            } else {
                c
            };
            c * rolling_radius(&a.shape).max(rolling_radius(&b.shape))
        })
    }

    /// Whether any pair can bounce.
    fn bouncy(self, bodies: &[Body]) -> bool {
        self.restitution.is_some_and(|e| {
            e > 0.0
                || (self.per_body
                    && bodies
                        .iter()
                        .any(|b| b.alive && b.restitution.is_some_and(|r| r > 0.0)))
        })
    }
}

/// Soft constraint coefficients (Box2D's `b2Softness`).
#[derive(Clone, Copy, Debug, Default)]
struct Softness {
    bias_rate: f32,
    mass_scale: f32,
    impulse_scale: f32,
}

impl Softness {
    const RIGID: Softness = Softness {
        bias_rate: 0.0,
        mass_scale: 1.0,
        impulse_scale: 0.0,
    };

    fn new(hertz: f32, zeta: f32, h: f32) -> Softness {
        if hertz == 0.0 {
            return Softness::RIGID;
        }
        let omega = 2.0 * std::f32::consts::PI * hertz;
        let a1 = 2.0 * zeta + h * omega;
        let a2 = h * omega * a1;
        let a3 = 1.0 / (1.0 + a2);
        Softness {
            bias_rate: omega / a1,
            mass_scale: a2 * a3,
            impulse_scale: a3,
        }
    }
}

/// The solver's buffers, reused every step.
#[derive(Default)]
pub(crate) struct Solver {
    /// The contacts with an awake body, by index.
    active: Vec<u32>,
    /// The contacts by colour, four per chunk (see [`wide`]).
    chunks: Vec<wide::Chunk>,
    /// Beside each chunk when restitution is on.
    bounces: Vec<wide::Bounce>,
    /// Beside each chunk when rolling resistance is on.
    rollings: Vec<wide::Rolling>,
    /// Contacts that found no colour, solved one at a time after the chunks.
    constraints: Vec<Constraint>,
    // Scratch for the colouring.
    body_colors: Vec<u32>,
    colors: Vec<Option<u8>>,
    by_color: Vec<u32>,
    softness: Softness,
    static_softness: Softness,
    clamp: MassClamp,
    inv_h: f32,
    push_out: f32,
    slop: f32,
    materials: Materials,
    /// Whether some pair has a restitution above zero (then every chunk has a bounce).
    bouncy: bool,
}

/// The velocities of a constraint's two bodies while it is being solved, loaded once
/// and written back once.
struct Motion {
    va: Vec3A,
    wa: Vec3A,
    vb: Vec3A,
    wb: Vec3A,
}

impl Motion {
    #[inline(always)]
    fn load(states: &[BodyState], c: &Constraint) -> Motion {
        let (sa, sb) = (&states[c.a as usize], &states[c.b as usize]);
        Motion {
            va: sa.v,
            wa: sa.w,
            vb: sb.v,
            wb: sb.w,
        }
    }

    /// Speed of b's anchor `rb` relative to a's `ra` along `dir`.
    #[inline(always)]
    fn speed_along(&self, ra: Vec3A, rb: Vec3A, dir: Vec3A) -> f32 {
        dir.dot(self.vb - self.va) + self.wb.dot(rb.cross(dir)) - self.wa.dot(ra.cross(dir))
    }

    /// Applies the angular impulse `lambda` about `n` to b and its opposite to a.
    #[inline(always)]
    fn twist(&mut self, ia: &Mat3A, ib: &Mat3A, n: Vec3A, lambda: f32) {
        self.wa -= *ia * n * lambda;
        self.wb += *ib * n * lambda;
    }

    /// Applies the angular impulse vector `lambda` to b and its opposite to a.
    #[inline(always)]
    fn turn(&mut self, ia: &Mat3A, ib: &Mat3A, lambda: Vec3A) {
        self.wa -= *ia * lambda;
        self.wb += *ib * lambda;
    }

    /// Applies `lambda` along `dir` to b and its opposite to a; `angular` holds
    /// `I⁻¹ (r × dir)` of a and b.
    #[inline(always)]
    fn apply(
        &mut self,
        inv_mass: [f32; 2],
        dir: Vec3A,
        angular_a: Vec3A,
        angular_b: Vec3A,
        lambda: f32,
    ) {
        self.va -= dir * (inv_mass[0] * lambda);
        self.wa -= angular_a * lambda;
        self.vb += dir * (inv_mass[1] * lambda);
        self.wb += angular_b * lambda;
    }

    /// Static and sleeping bodies have zero inverse mass and inertia, so their
    /// velocities are still zero here; writing them back is harmless and avoids a
    /// branch.
    #[inline(always)]
    fn store(self, states: &mut [BodyState], c: &Constraint) {
        let sa = &mut states[c.a as usize];
        sa.v = self.va;
        sa.w = self.wa;
        let sb = &mut states[c.b as usize];
        sb.v = self.vb;
        sb.w = self.wb;
    }
}

/// Asks the cache for every line of `*x` without waiting for it (a no-op off x86-64).
#[inline(always)]
fn prefetch<T>(x: &T) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        let p = (x as *const T).cast::<i8>();
        for line in 0..std::mem::size_of::<T>().div_ceil(64) {
            // SAFETY: a prefetch is a hint: it never faults and reads nothing, and SSE
            // is part of the x86-64 baseline.
            unsafe { _mm_prefetch::<_MM_HINT_T0>(p.wrapping_add(64 * line)) };
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = x;
}

/// `v` scaled back onto the circle of radius `limit` if it lies outside.
#[inline(always)]
fn within_circle(v: [f32; 2], limit: f32) -> [f32; 2] {
    let len2 = v[0] * v[0] + v[1] * v[1];
    if len2 > limit * limit {
        let scale = limit / len2.sqrt();
        [v[0] * scale, v[1] * scale]
    } else {
        v
    }
}

/// `I⁻¹ (r × n)` of both bodies: recomputed rather than stored, like the tangents'.
#[inline(always)]
fn normal_angular(ia: &Mat3A, ib: &Mat3A, p: &Point, n: Vec3A) -> [Vec3A; 2] {
    [*ia * p.ra.cross(n), *ib * p.rb.cross(n)]
}

/// `1 / (J M⁻¹ Jᵀ)` of one row, or 0 when neither body can move.
#[inline]
fn effective_mass(
    inv_mass: [f32; 2],
    ra: Vec3A,
    rb: Vec3A,
    dir: Vec3A,
    ang_a: Vec3A,
    ang_b: Vec3A,
) -> f32 {
    let k = inv_mass[0] + inv_mass[1] + ra.cross(dir).dot(ang_a) + rb.cross(dir).dot(ang_b);
    if k > 0.0 {
        1.0 / k
    } else {
        0.0
    }
}

impl Solver {
    /// Builds one constraint per manifold that touches an awake body: four-wide chunks
    /// by colour, scalar constraints for the rest.
    pub(crate) fn prepare(
        &mut self,
        bodies: &[Body],
        states: &[BodyState],
        contacts: &[ContactPair],
        effects: &Effects,
        per_body_materials: bool,
        h: f32,
    ) {
        let params = effects.contact.unwrap_or_default();
        // A spring stiffer than a quarter of the substep rate is not resolved by the
        // substeps and rings instead.
        let cap = 0.25 / h;
        self.softness = Softness::new(params.hertz.min(cap), params.damping_ratio, h);
        self.static_softness =
            Softness::new((2.0 * params.hertz).min(cap), params.damping_ratio, h);
        self.clamp = MassClamp {
            up: effects
                .gravity
                .map_or(Vec3A::ZERO, |g| -Vec3A::from(g).normalize_or_zero()),
        };
        self.inv_h = 1.0 / h;
        self.push_out = params.push_out;
        self.slop = params.slop;
        self.materials = Materials {
            friction: effects.friction,
            restitution: effects.restitution,
            // A zero coefficient is the effect left out, unless some body has its own.
            rolling: effects
                .rolling_resistance
                .filter(|&c| c > 0.0 || per_body_materials),
            per_body: per_body_materials,
        };
        self.bouncy = self.materials.bouncy(bodies);
        self.active.clear();
        self.active.extend((0..contacts.len() as u32).filter(|&i| {
            let pair = contacts[i as usize].pair;
            let (a, b) = (&bodies[pair.lo as usize], &bodies[pair.hi as usize]);
            // Sensors only report overlaps.
            (a.is_awake_dynamic() || b.is_awake_dynamic()) && !(a.sensor || b.sensor)
        }));
        self.build_chunks(contacts, states, bodies);
    }

    /// The scalar constraint of contact `index` (one that found no colour).
    fn constraint(
        clamp: MassClamp,
        index: usize,
        c: &ContactPair,
        states: &[BodyState],
        (mu, restitution): (f32, f32),
        rolling: f32,
        friction: bool,
    ) -> Constraint {
        let (ia, ib) = (c.pair.lo as usize, c.pair.hi as usize);
        let (sa, sb) = (&states[ia], &states[ib]);
        let n = Vec3A::from(c.manifold.normal);
        let (t1, t2) = n.any_orthonormal_pair();
        let scale = clamp.scales([sa.inv_mass, sb.inv_mass], n);
        let inv_mass = [sa.inv_mass * scale[0], sb.inv_mass * scale[1]];
        let (inv_ia, inv_ib) = (sa.inv_i * scale[0], sb.inv_i * scale[1]);
        let count = c.manifold.points.len().min(4);
        let mut constraint = Constraint {
            a: ia as u32,
            b: ib as u32,
            contact: index as u32,
            normal: n,
            tangents: [t1, t2],
            inv_mass,
            scale,
            fixed: sa.inv_mass == 0.0 || sb.inv_mass == 0.0,
            count: count as u8,
            points: [Point::default(); 4],
            friction: Friction::default(),
            mu,
            restitution,
            step_impulse: 0.0,
            rolling: Rolling::default(),
        };
        if rolling > 0.0 {
            constraint.rolling = Rolling::new(rolling, &inv_ia, &inv_ib, [t1, t2]);
        }
        // The lever arms are the ones frozen when the manifold was computed (see
        // `stages::narrow_phase::recyclable`), not re-derived from today's points.
        let (mut centre_a, mut centre_b) = (Vec3A::ZERO, Vec3A::ZERO);
        for (((p, mp), cached), anchor) in constraint
            .points
            .iter_mut()
            .zip(&c.manifold.points)
            .zip(&c.impulses)
            .zip(&c.anchors)
        {
            let (ra, rb) = (Vec3A::from(anchor.arm_a), Vec3A::from(anchor.arm_b));
            centre_a += ra;
            centre_b += rb;
            p.ra = ra;
            p.rb = rb;
            p.adjusted_separation = mp.distance - (rb - ra).dot(n);
            let [na, nb] = normal_angular(&inv_ia, &inv_ib, p, n);
            p.normal_mass = effective_mass(inv_mass, ra, rb, n, na, nb);
            p.normal_impulse = cached.normal;
            let dv = sb.v + sb.w.cross(rb) - sa.v - sa.w.cross(ra);
            p.relative_velocity = dv.dot(n);
        }
        if friction && count > 0 {
            let (centre_a, centre_b) = (centre_a / count as f32, centre_b / count as f32);
            for p in &mut constraint.points[..count] {
                p.twist_arm = (p.ra - centre_a).reject_from_normalized(n).length();
            }
            let f = &mut constraint.friction;
            (f.ra, f.rb) = (centre_a, centre_b);
            let mass = |t: Vec3A| {
                let (aa, ab) = (inv_ia * f.ra.cross(t), inv_ib * f.rb.cross(t));
                effective_mass(inv_mass, f.ra, f.rb, t, aa, ab)
            };
            f.tangent_mass = [mass(t1), mass(t2)];
            let k = n.dot(inv_ia * n) + n.dot(inv_ib * n);
            f.twist_mass = if k > 0.0 { 1.0 / k } else { 0.0 };
            let tangent = Vec3A::from(c.friction.tangent);
            f.tangent_impulse = [tangent.dot(t1), tangent.dot(t2)];
            f.twist_impulse = c.friction.twist;
        }
        constraint
    }

    /// Applies last step's impulses (normal ones matched by feature id) as a starting
    /// guess.
    pub(crate) fn warm_start(&mut self, states: &mut [BodyState]) {
        let friction = self.materials.friction.is_some();
        let mut rollings = self.rollings.iter();
        for chunk in &self.chunks {
            chunk.warm_start(states, friction, rollings.next());
        }
        for c in &self.constraints {
            let mut m = Motion::load(states, c);
            let (ia, ib) = c.inertia(states);
            for p in c.points[..c.count as usize]
                .iter()
                .filter(|p| p.normal_impulse != 0.0)
            {
                let [na, nb] = normal_angular(&ia, &ib, p, c.normal);
                m.apply(c.inv_mass, c.normal, na, nb, p.normal_impulse);
            }
            if friction {
                let f = &c.friction;
                for (t, &lambda) in c.tangents.iter().zip(&f.tangent_impulse) {
                    let (aa, ab) = (ia * f.ra.cross(*t), ib * f.rb.cross(*t));
                    m.apply(c.inv_mass, *t, aa, ab, lambda);
                }
                m.twist(&ia, &ib, c.normal, f.twist_impulse);
            }
            if c.rolling.resistance > 0.0 {
                let [t1, t2] = c.tangents;
                let r = &c.rolling;
                m.turn(&ia, &ib, t1 * r.impulse[0] + t2 * r.impulse[1]);
            }
            m.store(states, c);
        }
    }

    /// One pass over every contact: non-penetration with the soft bias (`use_bias`), or
    /// without it (relaxation) followed by Coulomb friction if that effect is on.
    pub(crate) fn solve(&mut self, states: &mut [BodyState], use_bias: bool) {
        let (inv_h, push_out, slop) = (self.inv_h, self.push_out, self.slop);
        // Friction only in the relaxation pass (rapier 0.36's default): friction that
        // reacts to the bias pass's push-out velocities pumps a tall stack's lean, and
        // leaving it out makes the biased pass a third cheaper. The 5,050-cube
        // pyramid's kinetic energy after 1,000 steps: 6 J this way, 4,000 J with
        // friction in both passes.
        let friction = !use_bias && self.materials.friction.is_some();
        let (softness, static_softness) = (self.softness, self.static_softness);
        let solve_one = |c: &mut Constraint, states: &mut [BodyState]| {
            let soft = match (use_bias, c.fixed) {
                (false, _) => Softness::RIGID,
                (true, false) => softness,
                (true, true) => static_softness,
            };
            let (sa, sb) = (&states[c.a as usize], &states[c.b as usize]);
            let n = c.normal;
            // (dq r) · n = r · (dq⁻¹ n): one rotation per body instead of one per point.
            let (na, nb) = (sa.dq.inverse() * n, sb.dq.inverse() * n);
            let moved = (sb.dp - sa.dp).dot(n);
            let (ia, ib) = c.inertia(states);
            let mut m = Motion::load(states, c);
            let (mut total, mut twist_limit) = (0.0, 0.0);
            for p in &mut c.points[..c.count as usize] {
                // Current separation from how far the anchors moved this step.
                let s = moved + p.rb.dot(nb) - p.ra.dot(na) + p.adjusted_separation;
                let (bias, mass_scale, impulse_scale) = if s > 0.0 {
                    // Speculative: allow closing exactly the gap in this substep.
                    (s * inv_h, 1.0, 0.0)
                } else {
                    (
                        (soft.bias_rate * (s + slop).min(0.0)).max(-push_out),
                        soft.mass_scale,
                        soft.impulse_scale,
                    )
                };
                let vn = m.speed_along(p.ra, p.rb, n);
                let impulse =
                    -p.normal_mass * mass_scale * (vn + bias) - impulse_scale * p.normal_impulse;
                let accumulated = (p.normal_impulse + impulse).max(0.0);
                let impulse = accumulated - p.normal_impulse;
                p.normal_impulse = accumulated;
                p.max_normal_impulse = p.max_normal_impulse.max(impulse);
                total += accumulated;
                twist_limit += accumulated * p.twist_arm;
                // A speculative point that stays open (a third of a pyramid's: the gaps
                // between neighbours in a row) changes nothing: skip the arithmetic.
                if impulse != 0.0 {
                    let [ang_a, ang_b] = normal_angular(&ia, &ib, p, n);
                    m.apply(c.inv_mass, n, ang_a, ang_b, impulse);
                }
            }
            if !use_bias {
                // Each substep applies the accumulated impulse as it ends the relaxation.
                c.step_impulse += total;
            }
            if friction {
                let mu = c.mu;
                let f = &mut c.friction;
                let limit = mu * total;
                if limit > 0.0 || f.tangent_impulse != [0.0, 0.0] || f.twist_impulse != 0.0 {
                    // Twist first: it changes the angular velocities the centre row reads
                    // at its lever arms.
                    let twist_limit = mu * twist_limit;
                    let spin = n.dot(m.wb - m.wa);
                    let old = f.twist_impulse;
                    f.twist_impulse = (old - f.twist_mass * spin).clamp(-twist_limit, twist_limit);
                    m.twist(&ia, &ib, n, f.twist_impulse - old);

                    let [t1, t2] = c.tangents;
                    let old = f.tangent_impulse;
                    // Coulomb cone: the friction impulse stays within a circle.
                    let new = within_circle(
                        [
                            old[0] - f.tangent_mass[0] * m.speed_along(f.ra, f.rb, t1),
                            old[1] - f.tangent_mass[1] * m.speed_along(f.ra, f.rb, t2),
                        ],
                        limit,
                    );
                    f.tangent_impulse = new;
                    let (a1, b1) = (ia * f.ra.cross(t1), ib * f.rb.cross(t1));
                    let (a2, b2) = (ia * f.ra.cross(t2), ib * f.rb.cross(t2));
                    m.apply(c.inv_mass, t1, a1, b1, new[0] - old[0]);
                    m.apply(c.inv_mass, t2, a2, b2, new[1] - old[1]);
                }
            }
            // With friction, in the relaxation pass only, for the same reason.
            if !use_bias && c.rolling.resistance > 0.0 {
                let [t1, t2] = c.tangents;
                let r = &mut c.rolling;
                let spin = m.wb - m.wa;
                let old = r.impulse;
                let new = within_circle(
                    [
                        old[0] - r.mass[0] * t1.dot(spin),
                        old[1] - r.mass[1] * t2.dot(spin),
                    ],
                    r.resistance * total,
                );
                r.impulse = new;
                m.turn(&ia, &ib, t1 * (new[0] - old[0]) + t2 * (new[1] - old[1]));
            }
            m.store(states, c);
        };
        let mut bounces = self.bounces.iter_mut();
        let mut rollings = self.rollings.iter_mut();
        for chunk in &mut self.chunks {
            chunk.solve(
                states,
                softness,
                static_softness,
                inv_h,
                push_out,
                slop,
                friction,
                use_bias,
                bounces.next(),
                rollings.next(),
            );
        }
        for c in &mut self.constraints {
            solve_one(c, states);
        }
    }

    /// Colours the active contacts and prepares each colour in chunks of four.
    fn build_chunks(&mut self, contacts: &[ContactPair], states: &[BodyState], bodies: &[Body]) {
        wide::color(
            self.active.iter().map(|&i| {
                let pair = contacts[i as usize].pair;
                (pair.lo, pair.hi)
            }),
            states,
            &mut self.body_colors,
            &mut self.colors,
        );
        self.constraints.clear();
        // Counting sort by colour, stable: contact order within a colour.
        let mut starts = [0usize; wide::COLORS + 1];
        for c in self.colors.iter().flatten() {
            starts[*c as usize + 1] += 1;
        }
        for k in 0..wide::COLORS {
            starts[k + 1] += starts[k];
        }
        let mut fill = starts;
        self.by_color.clear();
        self.by_color.resize(starts[wide::COLORS], 0);
        let friction = self.materials.friction.is_some();
        for (&i, c) in self.active.iter().zip(&self.colors) {
            match c {
                Some(c) => {
                    self.by_color[fill[*c as usize]] = i;
                    fill[*c as usize] += 1;
                }
                None => {
                    let c = &contacts[i as usize];
                    let (a, b) = (&bodies[c.pair.lo as usize], &bodies[c.pair.hi as usize]);
                    self.constraints.push(Self::constraint(
                        self.clamp,
                        i as usize,
                        c,
                        states,
                        self.materials.pair(a, b),
                        self.materials.rolling(a, b),
                        friction,
                    ))
                }
            }
        }
        let count: usize = (0..wide::COLORS)
            .map(|k| (starts[k + 1] - starts[k]).div_ceil(4))
            .sum();
        // Kept from step to step: chunks are prepared in place.
        self.chunks.resize(count, wide::Chunk::default());
        let bouncy = self.bouncy;
        self.bounces
            .resize(if bouncy { count } else { 0 }, wide::Bounce::default());
        let rolling = self.materials.rolling.is_some();
        self.rollings
            .resize(if rolling { count } else { 0 }, wide::Rolling::default());
        let mut chunks = self.chunks.iter_mut();
        let mut bounces = self.bounces.iter_mut();
        let mut rollings = self.rollings.iter_mut();
        for k in 0..wide::COLORS {
            for (j, group) in self.by_color[starts[k]..starts[k + 1]]
                .chunks(4)
                .enumerate()
            {
                // The colour order reads the contacts out of memory order, a cache
                // miss per pair: ask for the ones two chunks ahead while this one is
                // prepared (a fifth off preparing the pyramid's 13,000 contacts).
                let ahead = starts[k] + 4 * j + 8;
                for &i in self.by_color.get(ahead..ahead + 4).unwrap_or_default() {
                    prefetch(&contacts[i as usize]);
                }
                let chunk = chunks.next().expect("counted above");
                chunk.prepare(
                    group,
                    contacts,
                    states,
                    bodies,
                    self.materials,
                    self.clamp,
                    bounces.next(),
                    rollings.next(),
                );
            }
        }
    }

    /// Restitution (when on and non-zero) and storing the impulses for warm starting.
    pub(crate) fn finish(&mut self, states: &mut [BodyState], contacts: &mut [ContactPair]) {
        if self.bouncy {
            for (chunk, bounce) in self.chunks.iter_mut().zip(&self.bounces) {
                chunk.restitution(bounce, states, RESTITUTION_THRESHOLD);
            }
            for c in self.constraints.iter_mut().filter(|c| c.restitution > 0.0) {
                let e = c.restitution;
                let mut m = Motion::load(states, c);
                let (ia, ib) = c.inertia(states);
                for p in &mut c.points[..c.count as usize] {
                    if p.relative_velocity > -RESTITUTION_THRESHOLD || p.max_normal_impulse == 0.0 {
                        continue;
                    }
                    let vn = m.speed_along(p.ra, p.rb, c.normal);
                    let impulse = -p.normal_mass * (vn + e * p.relative_velocity);
                    let total = (p.normal_impulse + impulse).max(0.0);
                    let impulse = total - p.normal_impulse;
                    p.normal_impulse = total;
                    c.step_impulse += impulse;
                    let [ang_a, ang_b] = normal_angular(&ia, &ib, p, c.normal);
                    m.apply(c.inv_mass, c.normal, ang_a, ang_b, impulse);
                }
                m.store(states, c);
            }
        }
        for chunk in &self.chunks {
            chunk.store(contacts);
        }
        for c in &self.constraints {
            let contact = &mut contacts[c.contact as usize];
            contact.step_impulse = c.step_impulse;
            for (slot, p) in contact
                .impulses
                .iter_mut()
                .zip(&c.points[..c.count as usize])
            {
                *slot = CachedImpulse {
                    normal: p.normal_impulse,
                };
            }
            let f = &c.friction;
            contact.friction = CachedFriction {
                tangent: Vec3::from(
                    c.tangents[0] * f.tangent_impulse[0] + c.tangents[1] * f.tangent_impulse[1],
                ),
                twist: f.twist_impulse,
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{MassClamp, MAX_MASS_RATIO};
    use glam::Vec3A;

    /// The cut of a 1 kg body under a 1,000 kg one against the tilt of the normal.
    fn cut_at(degrees: f32) -> [f32; 2] {
        let clamp = MassClamp { up: Vec3A::Y };
        let (s, c) = degrees.to_radians().sin_cos();
        clamp.scales([1.0, 1e-3], Vec3A::new(s, c, 0.0))
    }

    #[test]
    fn mass_clamp_cuts_the_lower_light_body_to_the_ratio() {
        let full = MAX_MASS_RATIO * 1e-3;
        assert_eq!(cut_at(0.0), [full, 1.0]);
        assert_eq!(cut_at(59.0), [full, 1.0]);
        // Upside down the light body is above: nothing to cut, either way round.
        assert_eq!(cut_at(180.0), [1.0, 1.0]);
        let clamp = MassClamp { up: Vec3A::Y };
        assert_eq!(clamp.scales([1e-3, 1.0], -Vec3A::Y), [1.0, full]);
        // Pairs within the ratio, static partners and no gravity are left alone.
        assert_eq!(clamp.scales([1.0, 0.5], Vec3A::Y), [1.0, 1.0]);
        assert_eq!(clamp.scales([1.0, 0.0], Vec3A::Y), [1.0, 1.0]);
        let weightless = MassClamp { up: Vec3A::ZERO };
        assert_eq!(weightless.scales([1.0, 1e-3], Vec3A::Y), [1.0, 1.0]);
    }

    #[test]
    fn mass_clamp_fades_continuously_to_the_horizontal() {
        // Warm starting carries impulses across steps, so a small tilt of the normal
        // must make a small change of the cut: no step anywhere from 0° to 90°.
        let mut last = cut_at(0.0)[0];
        for tenth in 1..=900 {
            let now = cut_at(tenth as f32 / 10.0)[0];
            assert!(
                now >= last && now - last < 0.01,
                "{last} -> {now} at {tenth}"
            );
            last = now;
        }
        assert!((last - 1.0).abs() < 1e-5, "{last}");
    }
}
