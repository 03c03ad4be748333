//! The solver's inner loops four constraints at a time (Box2D v3's wide solver, in 3D).
//!
//! Why: one constraint at a time the solver is a chain of dependent scalar operations
//! (dot products end in horizontal adds), and it was two thirds of a pyramid step. The
//! constraints are coloured so that no two in a colour share a dynamic body; a colour is
//! then solved in chunks of four, one constraint per SIMD lane, with the bodies'
//! velocities gathered into lanes and scattered back. Constraints that find no colour
//! (a body in more than [`COLORS`] of them) are solved one at a time afterwards.
//!
//! Order is deterministic: colours are assigned greedily in constraint order (which is
//! pair order), chunks follow constraint order within a colour.

use super::{MassClamp, Materials, Softness};
use crate::body::{Body, BodyState};
use crate::contacts::{CachedFriction, CachedImpulse, ContactPair};
use glam::{BVec4A, Mat3A, Mat4, Quat, Vec3, Vec3A, Vec4};

/// Colours available before a constraint overflows to the scalar path; a body touching
/// more constraints than this is rare outside piles of small debris.
pub(super) const COLORS: usize = 24;

/// Three lanes of 3D vectors, one vector per lane.
#[derive(Clone, Copy, Debug, Default)]
struct V4 {
    x: Vec4,
    y: Vec4,
    z: Vec4,
}

impl V4 {
    #[inline(always)]
    fn dot(self, o: V4) -> Vec4 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    #[inline(always)]
    fn cross(self, o: V4) -> V4 {
        V4 {
            x: self.y * o.z - self.z * o.y,
            y: self.z * o.x - self.x * o.z,
            z: self.x * o.y - self.y * o.x,
        }
    }

    #[inline(always)]
    fn add(self, o: V4) -> V4 {
        V4 {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }

    #[inline(always)]
    fn sub(self, o: V4) -> V4 {
        V4 {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }

    #[inline(always)]
    fn scale(self, s: Vec4) -> V4 {
        V4 {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }

    /// `self` in the lanes where `pick` is true, `other` elsewhere.
    #[inline(always)]
    fn select(self, pick: BVec4A, other: V4) -> V4 {
        V4 {
            x: Vec4::select(pick, self.x, other.x),
            y: Vec4::select(pick, self.y, other.y),
            z: Vec4::select(pick, self.z, other.z),
        }
    }

    /// Zero in the lanes where `keep` is false.
    #[inline(always)]
    fn masked(self, keep: BVec4A) -> V4 {
        V4 {
            x: Vec4::select(keep, self.x, Vec4::ZERO),
            y: Vec4::select(keep, self.y, Vec4::ZERO),
            z: Vec4::select(keep, self.z, Vec4::ZERO),
        }
    }
}

/// Four 3×3 matrices, one per lane, by columns.
struct M4 {
    cols: [V4; 3],
}

impl M4 {
    #[inline(always)]
    fn from_lanes(m: [Mat3A; 4]) -> M4 {
        M4 {
            cols: [
                transpose(m.map(|m| m.x_axis)),
                transpose(m.map(|m| m.y_axis)),
                transpose(m.map(|m| m.z_axis)),
            ],
        }
    }

    #[inline(always)]
    fn mul(&self, v: V4) -> V4 {
        self.cols[0]
            .scale(v.x)
            .add(self.cols[1].scale(v.y))
            .add(self.cols[2].scale(v.z))
    }
}

/// Four quaternions, one per lane.
#[derive(Clone, Copy, Debug, Default)]
struct Q4 {
    v: V4,
    w: Vec4,
}

impl Q4 {
    /// `q v q⁻¹`, the rotation of `v` by each lane's quaternion.
    #[inline(always)]
    fn rotate(self, v: V4) -> V4 {
        let t = self.v.cross(v).scale(Vec4::splat(2.0));
        v.add(t.scale(self.w)).add(self.v.cross(t))
    }

    /// `q⁻¹ v q`: the rotation by the conjugate.
    #[inline(always)]
    fn rotate_back(self, v: V4) -> V4 {
        Q4 {
            v: self.v.scale(Vec4::splat(-1.0)),
            w: self.w,
        }
        .rotate(v)
    }
}

/// One lane-point of a chunk: point `k` of each of the four constraints (a constraint
/// with fewer points has a zero effective mass there, which makes every impulse zero).
#[derive(Clone, Copy, Debug, Default)]
struct WidePoint {
    ra: V4,
    rb: V4,
    /// `I⁻¹ (r × n)` of a and b, fixed for the step: stored here since gathering the
    /// bodies' inertia tensors into lanes would cost more.
    ang_a: V4,
    ang_b: V4,
    adjusted_separation: Vec4,
    normal_mass: Vec4,
    normal_impulse: Vec4,
    twist_arm: Vec4,
}

/// What restitution needs of a chunk, kept beside it only when the scene has that
/// effect: the solver streams chunks a dozen times per step, and these would be a
/// twelfth of every chunk for nothing.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Bounce {
    /// Normal velocity of each point before solving.
    relative_velocity: [Vec4; 4],
    /// Largest normal impulse of the step: restitution applies only where the contact
    /// actually pushed.
    max_normal_impulse: [Vec4; 4],
    /// Each lane's coefficient of restitution.
    restitution: Vec4,
}

/// The rolling resistance rows of a chunk (the scalar `Rolling`, four lanes), kept beside
/// it only when the scene has that effect.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Rolling {
    /// Each lane's coefficient times its larger rolling radius; lanes at zero (boxes on
    /// boxes, padding) are left untouched bit for bit.
    resistance: Vec4,
    /// `I⁻¹ t` of a and b for each tangent.
    t1_ang_a: V4,
    t1_ang_b: V4,
    t2_ang_a: V4,
    t2_ang_b: V4,
    mass: [Vec4; 2],
    impulse: [Vec4; 2],
}

impl Rolling {
    /// Applies the angular impulses `d1` about t1 and `d2` about t2 to b (their opposite
    /// to a) in the lanes with a resistance.
    #[inline(always)]
    fn turn(&self, g: &mut Bodies, d1: Vec4, d2: Vec4) {
        let active = self.resistance.cmpgt(Vec4::ZERO);
        let wa =
            g.wa.sub(self.t1_ang_a.scale(d1))
                .sub(self.t2_ang_a.scale(d2));
        let wb =
            g.wb.add(self.t1_ang_b.scale(d1))
                .add(self.t2_ang_b.scale(d2));
        g.wa = wa.select(active, g.wa);
        g.wb = wb.select(active, g.wb);
    }

    /// One relaxation pass of the rows, limited by the lanes' total normal impulses.
    #[inline(always)]
    fn solve(&mut self, g: &mut Bodies, t1: V4, t2: V4, total: Vec4) {
        if !self.resistance.cmpgt(Vec4::ZERO).any() {
            return;
        }
        let spin = g.wb.sub(g.wa);
        let old = self.impulse;
        let new = within_circle(
            [
                old[0] - self.mass[0] * t1.dot(spin),
                old[1] - self.mass[1] * t2.dot(spin),
            ],
            self.resistance * total,
        );
        self.impulse = new;
        self.turn(g, new[0] - old[0], new[1] - old[1]);
    }
}

/// `v` scaled back onto the circle of radius `limit` in the lanes where it lies outside.
#[inline(always)]
fn within_circle(v: [Vec4; 2], limit: Vec4) -> [Vec4; 2] {
    let len2 = v[0] * v[0] + v[1] * v[1];
    let over = len2.cmpgt(limit * limit);
    let scale = Vec4::select(
        over,
        limit / len2.max(Vec4::splat(f32::MIN_POSITIVE)).sqrt(),
        Vec4::ONE,
    );
    [v[0] * scale, v[1] * scale]
}

/// Four constraints of one colour.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Chunk {
    /// The contact pairs in the lanes, for writing the impulses back.
    contacts: [u32; 4],
    a: [u32; 4],
    b: [u32; 4],
    lanes: u8,
    /// Points of each lane's manifold.
    counts: [u8; 4],
    normal: V4,
    t1: V4,
    t2: V4,
    inv_mass_a: Vec4,
    inv_mass_b: Vec4,
    /// Lanes whose constraint touches a static or sleeping body (stiffer softness).
    fixed: BVec4A,
    points: [WidePoint; 4],
    // Friction at the centre of the points, and twist about the normal.
    fra: V4,
    frb: V4,
    t1_ang_a: V4,
    t1_ang_b: V4,
    t2_ang_a: V4,
    t2_ang_b: V4,
    tangent_mass: [Vec4; 2],
    tangent_impulse: [Vec4; 2],
    twist_ang_a: V4,
    twist_ang_b: V4,
    twist_mass: Vec4,
    twist_impulse: Vec4,
    /// Each lane's friction coefficient.
    friction: Vec4,
    /// Each lane's normal impulse over the step so far.
    step_impulse: Vec4,
}

/// The velocities and step motion of a chunk's bodies, gathered into lanes.
struct Bodies {
    va: V4,
    wa: V4,
    vb: V4,
    wb: V4,
    dpa: V4,
    dpb: V4,
    dqa: Q4,
    dqb: Q4,
}

impl Chunk {
    /// Prepares up to four contact pairs (one colour) straight into lanes: the rows of
    /// the scalar `Solver::constraint`, computed four at a time.
    ///
    /// Why not build scalar constraints and transpose them: preparing every constraint
    /// twice (once per row, once per lane) cost as much as two solver passes.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn prepare(
        &mut self,
        indices: &[u32],
        contacts: &[ContactPair],
        states: &[BodyState],
        bodies: &[Body],
        materials: Materials,
        clamp: MassClamp,
        mut bounce: Option<&mut Bounce>,
        rolling: Option<&mut Rolling>,
    ) {
        let lanes = indices.len();
        // Padding lanes repeat the first contact; every mass and impulse of theirs is
        // masked to zero below, and they are never written back.
        let index = |i: usize| indices[if i < lanes { i } else { 0 }];
        let cs: [&ContactPair; 4] = std::array::from_fn(|i| &contacts[index(i) as usize]);
        let a: [u32; 4] = cs.map(|c| c.pair.lo);
        let b: [u32; 4] = cs.map(|c| c.pair.hi);
        let (sa, sb): ([&BodyState; 4], [&BodyState; 4]) = (
            std::array::from_fn(|i| &states[a[i] as usize]),
            std::array::from_fn(|i| &states[b[i] as usize]),
        );
        let live = Vec4::from_array(std::array::from_fn(|i| if i < lanes { 1.0 } else { 0.0 }))
            .cmpgt(Vec4::ZERO);
        let n = transpose(cs.map(|c| Vec3A::from(c.manifold.normal)));
        let tangents = cs.map(|c| Vec3A::from(c.manifold.normal).any_orthonormal_pair());
        let t1 = transpose(tangents.map(|t| t.0));
        let t2 = transpose(tangents.map(|t| t.1));
        let scales: [[f32; 2]; 4] = std::array::from_fn(|i| {
            clamp.scales(
                [sa[i].inv_mass, sb[i].inv_mass],
                Vec3A::from(cs[i].manifold.normal),
            )
        });
        let inv_mass_a = Vec4::from_array(std::array::from_fn(|i| sa[i].inv_mass * scales[i][0]));
        let inv_mass_b = Vec4::from_array(std::array::from_fn(|i| sb[i].inv_mass * scales[i][1]));
        let ia = M4::from_lanes(std::array::from_fn(|i| sa[i].inv_i * scales[i][0]));
        let ib = M4::from_lanes(std::array::from_fn(|i| sb[i].inv_i * scales[i][1]));
        let counts = cs.map(|c| c.manifold.points.len().min(4));
        let count4 = Vec4::from_array(counts.map(|k| k as f32));
        let zero = Vec4::ZERO;
        let inverse = |k: Vec4, valid: BVec4A| Vec4::select(valid & k.cmpgt(zero), k.recip(), zero);

        let (mut centre_a, mut centre_b) = (V4::default(), V4::default());
        // Written field by field into the chunk in place: built whole and moved, each
        // of a pyramid's 3,300 chunks was one more 2 kB copy.
        for (k, wp) in self.points.iter_mut().enumerate() {
            let valid = live & count4.cmpgt(Vec4::splat(k as f32));
            // Lanes without a point k read their point 0: finite, and masked out.
            let at = |i: usize| k.min(counts[i] - 1);
            let anchors: [_; 4] = std::array::from_fn(|i| cs[i].anchors[at(i)]);
            let ra = transpose(anchors.map(|x| Vec3A::from(x.arm_a)));
            let rb = transpose(anchors.map(|x| Vec3A::from(x.arm_b)));
            let distance = Vec4::from_array(std::array::from_fn(|i| {
                cs[i].manifold.points[at(i)].distance
            }));
            let cached = Vec4::from_array(std::array::from_fn(|i| cs[i].impulses[at(i)].normal));
            let (ra_n, rb_n) = (ra.cross(n), rb.cross(n));
            let (ang_a, ang_b) = (ia.mul(ra_n), ib.mul(rb_n));
            let k_n = inv_mass_a + inv_mass_b + ra_n.dot(ang_a) + rb_n.dot(ang_b);
            *wp = WidePoint {
                ra,
                rb,
                ang_a,
                ang_b,
                adjusted_separation: distance - rb.sub(ra).dot(n),
                normal_mass: inverse(k_n, valid),
                normal_impulse: Vec4::select(valid, cached, zero),
                twist_arm: zero,
            };
            if let Some(bounce) = bounce.as_deref_mut() {
                let (va, wa) = (transpose(sa.map(|s| s.v)), transpose(sa.map(|s| s.w)));
                let (vb, wb) = (transpose(sb.map(|s| s.v)), transpose(sb.map(|s| s.w)));
                bounce.relative_velocity[k] = n.dot(vb.add(wb.cross(rb)).sub(va).sub(wa.cross(ra)));
                bounce.max_normal_impulse[k] = zero;
            }
            centre_a = centre_a.add(ra.masked(valid));
            centre_b = centre_b.add(rb.masked(valid));
        }
        // Friction acts at the centre of the points (see `Friction`).
        let per_point = count4.max(Vec4::ONE).recip();
        let (fra, frb) = (centre_a.scale(per_point), centre_b.scale(per_point));
        for (k, wp) in self.points.iter_mut().enumerate() {
            let valid = live & count4.cmpgt(Vec4::splat(k as f32));
            let off = wp.ra.sub(fra);
            let along = off.sub(n.scale(off.dot(n)));
            wp.twist_arm = Vec4::select(valid, along.dot(along).sqrt(), zero);
        }
        let tangent_row = |t: V4| {
            let (ra_t, rb_t) = (fra.cross(t), frb.cross(t));
            let (ang_a, ang_b) = (ia.mul(ra_t), ib.mul(rb_t));
            let k = inv_mass_a + inv_mass_b + ra_t.dot(ang_a) + rb_t.dot(ang_b);
            (ang_a, ang_b, inverse(k, live))
        };
        let (t1_ang_a, t1_ang_b, t1_mass) = tangent_row(t1);
        let (t2_ang_a, t2_ang_b, t2_mass) = tangent_row(t2);
        let (twist_ang_a, twist_ang_b) = (ia.mul(n), ib.mul(n));
        let twist_mass = inverse(n.dot(twist_ang_a) + n.dot(twist_ang_b), live);
        let cached_tangent = transpose(cs.map(|c| Vec3A::from(c.friction.tangent)));
        let cached_twist = Vec4::from_array(cs.map(|c| c.friction.twist));
        let fixed = inv_mass_a.cmpeq(zero) | inv_mass_b.cmpeq(zero);
        let pair_materials: [(f32, f32); 4] = if materials.per_body {
            std::array::from_fn(|i| materials.pair(&bodies[a[i] as usize], &bodies[b[i] as usize]))
        } else {
            [materials.pair(&bodies[a[0] as usize], &bodies[b[0] as usize]); 4]
        };
        self.friction = Vec4::from_array(pair_materials.map(|m| m.0));
        self.step_impulse = Vec4::ZERO;
        if let Some(bounce) = bounce {
            bounce.restitution = Vec4::from_array(pair_materials.map(|m| m.1));
        }
        if let Some(rolling) = rolling {
            let resistance = std::array::from_fn(|i| {
                if i < lanes {
                    materials.rolling(&bodies[a[i] as usize], &bodies[b[i] as usize])
                } else {
                    0.0
                }
            });
            let row = |t: V4| {
                let (ang_a, ang_b) = (ia.mul(t), ib.mul(t));
                (ang_a, ang_b, inverse(t.dot(ang_a) + t.dot(ang_b), live))
            };
            let (t1_ang_a, t1_ang_b, t1_mass) = row(t1);
            let (t2_ang_a, t2_ang_b, t2_mass) = row(t2);
            *rolling = Rolling {
                resistance: Vec4::from_array(resistance),
                t1_ang_a,
                t1_ang_b,
                t2_ang_a,
                t2_ang_b,
                mass: [t1_mass, t2_mass],
                impulse: [zero; 2],
            };
        }
        self.contacts = std::array::from_fn(index);
        self.a = a;
        self.b = b;
        self.lanes = lanes as u8;
        self.counts = counts.map(|k| k as u8);
        self.normal = n;
        self.t1 = t1;
        self.t2 = t2;
        self.inv_mass_a = inv_mass_a;
        self.inv_mass_b = inv_mass_b;
        self.fixed = fixed;
        self.fra = fra;
        self.frb = frb;
        self.t1_ang_a = t1_ang_a;
        self.t1_ang_b = t1_ang_b;
        self.t2_ang_a = t2_ang_a;
        self.t2_ang_b = t2_ang_b;
        self.tangent_mass = [t1_mass, t2_mass];
        self.tangent_impulse = [
            Vec4::select(live, cached_tangent.dot(t1), zero),
            Vec4::select(live, cached_tangent.dot(t2), zero),
        ];
        self.twist_ang_a = twist_ang_a;
        self.twist_ang_b = twist_ang_b;
        self.twist_mass = twist_mass;
        self.twist_impulse = Vec4::select(live, cached_twist, zero);
    }

    /// Restitution after the substeps, as the scalar `Solver::finish` does it: points
    /// that approached faster than the threshold and pushed get the bounce velocity.
    pub(super) fn restitution(
        &mut self,
        bounce: &Bounce,
        states: &mut [BodyState],
        threshold: f32,
    ) {
        let mut g = self.gather(states, false);
        let zero = Vec4::ZERO;
        for k in 0..4 {
            let p = self.points[k];
            let approach = bounce.relative_velocity[k];
            let e = bounce.restitution;
            let bounce = approach.cmplt(Vec4::splat(-threshold))
                & bounce.max_normal_impulse[k].cmpne(zero)
                & e.cmpgt(zero);
            if !bounce.any() {
                continue;
            }
            let vn = Self::speed(&g, p.ra, p.rb, self.normal);
            let impulse = -p.normal_mass * (vn + e * approach);
            let total = (p.normal_impulse + impulse).max(zero);
            let impulse = Vec4::select(bounce, total - p.normal_impulse, zero);
            self.points[k].normal_impulse += impulse;
            self.step_impulse += impulse;
            self.apply(&mut g, self.normal, p.ang_a, p.ang_b, impulse);
        }
        self.scatter(states, &g);
    }

    /// Writes the accumulated impulses back to the contact pairs for warm starting.
    pub(super) fn store(&self, contacts: &mut [ContactPair]) {
        let (t1, t2) = (untranspose(self.t1), untranspose(self.t2));
        for i in 0..self.lanes as usize {
            let contact = &mut contacts[self.contacts[i] as usize];
            contact.step_impulse = self.step_impulse[i];
            let count = self.counts[i] as usize;
            for (slot, wp) in contact.impulses[..count].iter_mut().zip(&self.points) {
                *slot = CachedImpulse {
                    normal: wp.normal_impulse[i],
                };
            }
            contact.friction = CachedFriction {
                tangent: Vec3::from(
                    t1[i] * self.tangent_impulse[0][i] + t2[i] * self.tangent_impulse[1][i],
                ),
                twist: self.twist_impulse[i],
            };
        }
    }

    fn gather(&self, states: &[BodyState], motion: bool) -> Bodies {
        // Padding lanes read the first lane's bodies; they are never written back.
        let lane = |i: usize| if i < self.lanes as usize { i } else { 0 };
        let (sa, sb): ([&BodyState; 4], [&BodyState; 4]) = (
            std::array::from_fn(|i| &states[self.a[lane(i)] as usize]),
            std::array::from_fn(|i| &states[self.b[lane(i)] as usize]),
        );
        let mut g = Bodies {
            va: transpose(sa.map(|s| s.v)),
            wa: transpose(sa.map(|s| s.w)),
            vb: transpose(sb.map(|s| s.v)),
            wb: transpose(sb.map(|s| s.w)),
            dpa: V4::default(),
            dpb: V4::default(),
            dqa: Q4::default(),
            dqb: Q4::default(),
        };
        if motion {
            g.dpa = transpose(sa.map(|s| s.dp));
            g.dpb = transpose(sb.map(|s| s.dp));
            g.dqa = transpose_quat(sa.map(|s| s.dq));
            g.dqb = transpose_quat(sb.map(|s| s.dq));
        }
        g
    }

    fn scatter(&self, states: &mut [BodyState], g: &Bodies) {
        // Static and sleeping bodies keep zero velocity (their inverse masses are zero),
        // so writing them back is harmless; lanes of one colour share no dynamic body.
        let (va, wa, vb, wb) = (
            untranspose(g.va),
            untranspose(g.wa),
            untranspose(g.vb),
            untranspose(g.wb),
        );
        for i in 0..self.lanes as usize {
            let sa = &mut states[self.a[i] as usize];
            sa.v = va[i];
            sa.w = wa[i];
            let sb = &mut states[self.b[i] as usize];
            sb.v = vb[i];
            sb.w = wb[i];
        }
    }

    #[inline(always)]
    fn apply(&self, g: &mut Bodies, dir: V4, ang_a: V4, ang_b: V4, lambda: Vec4) {
        g.va = g.va.sub(dir.scale(self.inv_mass_a * lambda));
        g.wa = g.wa.sub(ang_a.scale(lambda));
        g.vb = g.vb.add(dir.scale(self.inv_mass_b * lambda));
        g.wb = g.wb.add(ang_b.scale(lambda));
    }

    #[inline(always)]
    fn speed(g: &Bodies, ra: V4, rb: V4, dir: V4) -> Vec4 {
        dir.dot(g.vb.sub(g.va)) + g.wb.dot(rb.cross(dir)) - g.wa.dot(ra.cross(dir))
    }

    /// Applies the stored impulses (warm start).
    pub(super) fn warm_start(
        &self,
        states: &mut [BodyState],
        friction: bool,
        rolling: Option<&Rolling>,
    ) {
        let mut g = self.gather(states, false);
        for p in &self.points {
            self.apply(&mut g, self.normal, p.ang_a, p.ang_b, p.normal_impulse);
        }
        if friction {
            self.apply(
                &mut g,
                self.t1,
                self.t1_ang_a,
                self.t1_ang_b,
                self.tangent_impulse[0],
            );
            self.apply(
                &mut g,
                self.t2,
                self.t2_ang_a,
                self.t2_ang_b,
                self.tangent_impulse[1],
            );
            g.wa = g.wa.sub(self.twist_ang_a.scale(self.twist_impulse));
            g.wb = g.wb.add(self.twist_ang_b.scale(self.twist_impulse));
        }
        if let Some(r) = rolling {
            r.turn(&mut g, r.impulse[0], r.impulse[1]);
        }
        self.scatter(states, &g);
    }

    /// One pass: the same rows as the scalar `solve`, four constraints at once.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn solve(
        &mut self,
        states: &mut [BodyState],
        soft: Softness,
        static_soft: Softness,
        inv_h: f32,
        push_out: f32,
        slop: f32,
        friction: bool,
        use_bias: bool,
        mut bounce: Option<&mut Bounce>,
        rolling: Option<&mut Rolling>,
    ) {
        let mut g = self.gather(states, true);
        let n = self.normal;
        let na = g.dqa.rotate_back(n);
        let nb = g.dqb.rotate_back(n);
        let moved = g.dpb.sub(g.dpa).dot(n);
        let pick = |f: fn(&Softness) -> f32| {
            if use_bias {
                Vec4::select(
                    self.fixed,
                    Vec4::splat(f(&static_soft)),
                    Vec4::splat(f(&soft)),
                )
            } else {
                Vec4::splat(f(&Softness::RIGID))
            }
        };
        let bias_rate = pick(|s| s.bias_rate);
        let mass_scale = pick(|s| s.mass_scale);
        let impulse_scale = pick(|s| s.impulse_scale);
        let (inv_h4, zero) = (Vec4::splat(inv_h), Vec4::ZERO);
        let mut total = zero;
        let mut twist_limit = zero;
        for k in 0..4 {
            let p = self.points[k];
            let s = moved + p.rb.dot(nb) - p.ra.dot(na) + p.adjusted_separation;
            let open = s.cmpgt(zero);
            // Speculative lanes close exactly the gap in this substep, rigidly.
            let bias = Vec4::select(
                open,
                s * inv_h4,
                (bias_rate * (s + Vec4::splat(slop)).min(zero)).max(Vec4::splat(-push_out)),
            );
            let ms = Vec4::select(open, Vec4::ONE, mass_scale);
            let is = Vec4::select(open, zero, impulse_scale);
            let vn = Self::speed(&g, p.ra, p.rb, n);
            let impulse = -p.normal_mass * ms * (vn + bias) - is * p.normal_impulse;
            let accumulated = (p.normal_impulse + impulse).max(zero);
            let impulse = accumulated - p.normal_impulse;
            let wp = &mut self.points[k];
            wp.normal_impulse = accumulated;
            if let Some(bounce) = bounce.as_deref_mut() {
                bounce.max_normal_impulse[k] = bounce.max_normal_impulse[k].max(impulse);
            }
            total += accumulated;
            twist_limit += accumulated * p.twist_arm;
            self.apply(&mut g, n, p.ang_a, p.ang_b, impulse);
        }
        if !use_bias {
            // Each substep applies the accumulated impulse as it ends the relaxation.
            self.step_impulse += total;
        }
        if friction {
            let mu = self.friction;
            let limit = mu * total;
            let twist_limit = mu * twist_limit;
            let spin = n.dot(g.wb.sub(g.wa));
            let old = self.twist_impulse;
            self.twist_impulse = (old - self.twist_mass * spin).clamp(-twist_limit, twist_limit);
            let d = self.twist_impulse - old;
            g.wa = g.wa.sub(self.twist_ang_a.scale(d));
            g.wb = g.wb.add(self.twist_ang_b.scale(d));

            let old = self.tangent_impulse;
            let s1 = Self::speed(&g, self.fra, self.frb, self.t1);
            let s2 = Self::speed(&g, self.fra, self.frb, self.t2);
            // Coulomb cone: the friction impulse stays within a circle.
            let new = within_circle(
                [
                    old[0] - self.tangent_mass[0] * s1,
                    old[1] - self.tangent_mass[1] * s2,
                ],
                limit,
            );
            self.tangent_impulse = new;
            self.apply(
                &mut g,
                self.t1,
                self.t1_ang_a,
                self.t1_ang_b,
                new[0] - old[0],
            );
            self.apply(
                &mut g,
                self.t2,
                self.t2_ang_a,
                self.t2_ang_b,
                new[1] - old[1],
            );
        }
        if let (false, Some(r)) = (use_bias, rolling) {
            // With friction, in the relaxation pass only.
            r.solve(&mut g, self.t1, self.t2, total);
        }
        self.scatter(states, &g);
    }
}

/// Four vectors into lanes: a 4×4 transpose in registers, not twelve scalar inserts.
#[inline(always)]
fn transpose(v: [Vec3A; 4]) -> V4 {
    let m = Mat4::from_cols(
        v[0].extend(0.0),
        v[1].extend(0.0),
        v[2].extend(0.0),
        v[3].extend(0.0),
    )
    .transpose();
    V4 {
        x: m.x_axis,
        y: m.y_axis,
        z: m.z_axis,
    }
}

#[inline(always)]
fn transpose_quat(q: [Quat; 4]) -> Q4 {
    let m = Mat4::from_cols(q[0].into(), q[1].into(), q[2].into(), q[3].into()).transpose();
    Q4 {
        v: V4 {
            x: m.x_axis,
            y: m.y_axis,
            z: m.z_axis,
        },
        w: m.w_axis,
    }
}

#[inline(always)]
fn untranspose(v: V4) -> [Vec3A; 4] {
    let m = Mat4::from_cols(v.x, v.y, v.z, Vec4::ZERO).transpose();
    [
        Vec3A::from_vec4(m.x_axis),
        Vec3A::from_vec4(m.y_axis),
        Vec3A::from_vec4(m.z_axis),
        Vec3A::from_vec4(m.w_axis),
    ]
}

/// Colours the constraints greedily in order: each takes the lowest colour that none of
/// its dynamic bodies has yet. Returns the colour of each constraint, `None` for those
/// that found none (solved one at a time). `body_colors` is scratch, one mask per body.
pub(super) fn color(
    pairs: impl Iterator<Item = (u32, u32)>,
    states: &[BodyState],
    body_colors: &mut Vec<u32>,
    out: &mut Vec<Option<u8>>,
) {
    body_colors.clear();
    body_colors.resize(states.len(), 0);
    out.clear();
    for (a, b) in pairs {
        let (a, b) = (a as usize, b as usize);
        // Static and sleeping bodies are never written by the solver (zero inverse
        // mass), so they do not constrain the colouring.
        let mask_a = if states[a].inv_mass > 0.0 {
            body_colors[a]
        } else {
            0
        };
        let mask_b = if states[b].inv_mass > 0.0 {
            body_colors[b]
        } else {
            0
        };
        let free = !(mask_a | mask_b) & ((1u32 << COLORS) - 1);
        if free == 0 {
            out.push(None);
            continue;
        }
        let k = free.trailing_zeros();
        if states[a].inv_mass > 0.0 {
            body_colors[a] |= 1 << k;
        }
        if states[b].inv_mass > 0.0 {
            body_colors[b] |= 1 << k;
        }
        out.push(Some(k as u8));
    }
}
