use crate::error::ShapeError;
use crate::polytope::feasible::SlabSystem;
use crate::polytope::ConvexPolytope;
use crate::{Aabb, Pose};
use glam::Vec3;

/// The 13 directions every k-DOP here draws its axes from, deliberately *not* normalised:
/// with integer components a projection is a few additions, and slab values of a point are
/// exact sums of its coordinates. Ordered face (3), corner (4), edge (6), so that each
/// supported K takes a documented subset (see [`Kdop::axis_ids`]).
pub const KDOP_AXES: [Vec3; 13] = [
    Vec3::new(1.0, 0.0, 0.0),
    Vec3::new(0.0, 1.0, 0.0),
    Vec3::new(0.0, 0.0, 1.0),
    Vec3::new(1.0, 1.0, 1.0),
    Vec3::new(1.0, -1.0, 1.0),
    Vec3::new(1.0, 1.0, -1.0),
    Vec3::new(1.0, -1.0, -1.0),
    Vec3::new(1.0, 1.0, 0.0),
    Vec3::new(1.0, 0.0, 1.0),
    Vec3::new(0.0, 1.0, 1.0),
    Vec3::new(1.0, -1.0, 0.0),
    Vec3::new(1.0, 0.0, -1.0),
    Vec3::new(0.0, 1.0, -1.0),
];

const IDS_6: [u8; 3] = [0, 1, 2];
const IDS_14: [u8; 7] = [0, 1, 2, 3, 4, 5, 6];
const IDS_18: [u8; 9] = [0, 1, 2, 7, 8, 9, 10, 11, 12];
const IDS_26: [u8; 13] = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12];

/// A discrete-orientation polytope: the intersection of `K / 2` slabs
/// `min_i <= axis_i · x <= max_i` along fixed axes.
///
/// * `K = 6`: the 3 face normals (an AABB);
/// * `K = 14`: + the 4 cube diagonals;
/// * `K = 18`: face + the 6 edge directions (no diagonals);
/// * `K = 26`: all 13.
///
/// Any other `K` fails to compile. Slabs are stored interleaved, `[min_0, max_0, min_1, …]`.
///
/// ```
/// use impact_narrow::Kdop;
/// use glam::Vec3;
/// let k = Kdop::<14>::from_points([Vec3::ZERO, Vec3::ONE]).unwrap();
/// assert!(k.contains(Vec3::splat(0.5)));
/// assert!(!k.contains(Vec3::new(1.0, 0.0, 0.0))); // cut off by the (1,-1,-1) diagonal slab
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kdop<const K: usize> {
    /// `[min_0, max_0, min_1, max_1, …]`, projections onto [`Kdop::axes`].
    pub slabs: [f32; K],
}

/// A 6-DOP (an AABB in k-DOP form).
pub type Kdop6 = Kdop<6>;
/// A 14-DOP: faces and corners cut.
pub type Kdop14 = Kdop<14>;
/// An 18-DOP: faces and edges cut.
pub type Kdop18 = Kdop<18>;
/// A 26-DOP: faces, corners and edges cut.
pub type Kdop26 = Kdop<26>;

impl<const K: usize> Kdop<K> {
    /// Number of axes; referencing it rejects unsupported `K` at compile time.
    pub const AXIS_COUNT: usize = {
        assert!(
            K == 6 || K == 14 || K == 18 || K == 26,
            "Kdop<K> supports K = 6, 14, 18 or 26"
        );
        K / 2
    };

    /// Indices into [`KDOP_AXES`] of this K's axes, in slab order.
    pub fn axis_ids() -> &'static [u8] {
        match Self::AXIS_COUNT {
            3 => &IDS_6,
            7 => &IDS_14,
            9 => &IDS_18,
            _ => &IDS_26,
        }
    }

    /// Axis `i` (unnormalised).
    #[inline]
    pub fn axis(i: usize) -> Vec3 {
        KDOP_AXES[Self::axis_ids()[i] as usize]
    }

    /// Lower bound of slab `i`.
    #[inline]
    pub fn min(&self, i: usize) -> f32 {
        self.slabs[2 * i]
    }

    /// Upper bound of slab `i`.
    #[inline]
    pub fn max(&self, i: usize) -> f32 {
        self.slabs[2 * i + 1]
    }

    /// A validated k-DOP from interleaved slabs: finite, `min <= max` on each axis.
    /// Slabs need not be tight (a slab may not touch the polytope); an inconsistent set
    /// whose polytope is empty is allowed and overlaps nothing.
    pub fn new(slabs: [f32; K]) -> Result<Self, ShapeError> {
        if slabs.iter().any(|s| !s.is_finite()) {
            return Err(ShapeError::NonFinite { what: "k-DOP slab" });
        }
        for i in 0..Self::AXIS_COUNT {
            if slabs[2 * i] > slabs[2 * i + 1] {
                return Err(ShapeError::InvertedBounds { what: "k-DOP slab" });
            }
        }
        Ok(Kdop { slabs })
    }

    /// The tightest k-DOP around the points (min/max of their projections); `None` for an
    /// empty iterator.
    pub fn from_points(points: impl IntoIterator<Item = Vec3>) -> Option<Self> {
        let mut slabs = [0.0; K];
        for i in 0..Self::AXIS_COUNT {
            slabs[2 * i] = f32::INFINITY;
            slabs[2 * i + 1] = f32::NEG_INFINITY;
        }
        let mut any = false;
        for p in points {
            any = true;
            for i in 0..Self::AXIS_COUNT {
                let d = Self::axis(i).dot(p);
                slabs[2 * i] = slabs[2 * i].min(d);
                slabs[2 * i + 1] = slabs[2 * i + 1].max(d);
            }
        }
        any.then_some(Kdop { slabs })
    }

    /// Closed containment: inside every slab.
    #[inline]
    pub fn contains(&self, p: Vec3) -> bool {
        (0..Self::AXIS_COUNT).all(|i| {
            let d = Self::axis(i).dot(p);
            d >= self.min(i) && d <= self.max(i)
        })
    }

    /// The slab-interval test between two k-DOPs of the same K: `false` proves they are
    /// disjoint; `true` means every slab pair overlaps, which is *conservative* (two
    /// k-DOPs can be separated along an edge–edge direction that is not an axis). This is
    /// the test a k-DOP bounding-volume hierarchy uses; `overlaps` is the exact one.
    #[inline]
    pub fn intervals_overlap(&self, other: &Kdop<K>) -> bool {
        (0..Self::AXIS_COUNT).all(|i| self.min(i) <= other.max(i) && other.min(i) <= self.max(i))
    }

    /// The box of the three face slabs. It contains the polytope (and may be looser than
    /// the polytope's own AABB when the slabs are not tight).
    pub fn aabb(&self) -> Aabb {
        Aabb {
            min: Vec3::new(self.slabs[0], self.slabs[2], self.slabs[4]),
            max: Vec3::new(self.slabs[1], self.slabs[3], self.slabs[5]),
        }
    }

    /// The exact shape: the intersection of the slabs (empty for inconsistent slabs).
    pub fn polytope(&self) -> ConvexPolytope {
        ConvexPolytope::from_kdop(self)
    }

    /// Exact volume of the polytope (0 when flat or empty).
    ///
    /// ```
    /// use impact_narrow::Kdop;
    /// use glam::Vec3;
    /// // The 26-DOP of an octahedron |x| + |y| + |z| <= 1 is the octahedron: volume 4/3.
    /// let corners = [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z];
    /// let k = Kdop::<26>::from_points(corners).unwrap();
    /// assert!((k.volume() - 4.0 / 3.0).abs() < 1e-5);
    /// ```
    pub fn volume(&self) -> f32 {
        self.polytope().volume()
    }

    /// Whether the slabs have no common point. Decided by a small exact linear program on
    /// the slabs (no polytope is built), with the same f32-precision tolerance as
    /// [`ConvexPolytope::tolerance`], so a k-DOP of a single point is not empty.
    ///
    /// ```
    /// use impact_narrow::Kdop;
    /// // Inside the unit cube, but x + y + z >= 3.5: nothing left.
    /// let mut slabs = [0.0f32; 14];
    /// for i in 0..7 { slabs[2 * i] = -10.0; slabs[2 * i + 1] = 10.0; }
    /// for i in 0..3 { slabs[2 * i] = 0.0; slabs[2 * i + 1] = 1.0; }
    /// slabs[6] = 3.5;
    /// assert!(Kdop::<14>::new(slabs).unwrap().is_empty());
    /// slabs[6] = 3.0; // only the corner (1, 1, 1) is left
    /// assert!(!Kdop::<14>::new(slabs).unwrap().is_empty());
    /// ```
    pub fn is_empty(&self) -> bool {
        if self.slabs.iter().any(|s| !s.is_finite()) {
            return true;
        }
        !SlabSystem::of(self).feasible(&[])
    }

    /// The k-DOP of this one's polytope moved by `pose`: every transformed vertex is inside
    /// (each slab is widened by the polytope's tolerance and by the rounding of the
    /// projections), so the result is conservative. An empty k-DOP stays empty.
    ///
    /// ```
    /// use impact_narrow::{Kdop, Pose};
    /// use glam::{Quat, Vec3};
    /// let k = Kdop::<18>::from_points([Vec3::ZERO, Vec3::new(2.0, 1.0, 0.5)]).unwrap();
    /// let pose = Pose::new(Vec3::X, Quat::from_rotation_z(0.7)).unwrap();
    /// let moved = k.rebound(&pose);
    /// for v in k.polytope().vertices() {
    ///     assert!(moved.contains(pose.transform_point(*v)));
    /// }
    /// ```
    pub fn rebound(&self, pose: &Pose) -> Kdop<K> {
        let poly = self.polytope();
        let Some(mut out) =
            Kdop::from_points(poly.vertices().iter().map(|&v| pose.transform_point(v)))
        else {
            return *self;
        };
        for i in 0..Self::AXIS_COUNT {
            let axis = Self::axis(i);
            let magnitude = out.min(i).abs().max(out.max(i).abs());
            let margin = poly.tolerance() * axis.length() + 4.0 * f32::EPSILON * magnitude;
            out.slabs[2 * i] -= margin;
            out.slabs[2 * i + 1] += margin;
        }
        out
    }

    /// The same k-DOP shifted by `t` (exact up to the rounding of `axis · t`, so each slab
    /// is widened by that rounding to stay conservative).
    ///
    /// ```
    /// use impact_narrow::Kdop;
    /// use glam::Vec3;
    /// let k = Kdop::<14>::from_points([Vec3::ZERO, Vec3::new(1.0, 2.0, 0.5)]).unwrap();
    /// let t = Vec3::new(0.3, -4.0, 10.0);
    /// let moved = k.translated(t);
    /// for v in k.polytope().vertices() {
    ///     assert!(moved.contains(*v + t));
    /// }
    /// ```
    pub fn translated(&self, t: Vec3) -> Kdop<K> {
        let mut out = *self;
        for i in 0..Self::AXIS_COUNT {
            let shift = Self::axis(i).dot(t);
            let margin =
                2.0 * f32::EPSILON * (shift.abs() + self.min(i).abs().max(self.max(i).abs()));
            out.slabs[2 * i] += shift - margin;
            out.slabs[2 * i + 1] += shift + margin;
        }
        out
    }
}
