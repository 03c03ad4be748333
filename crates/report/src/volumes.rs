//! Section 1: bounding volumes fitted to the point sets of `fixtures/shapes/`.
//!
//! Each shape is centred on its centroid and fitted under random rotations. The exact
//! shape is the points' convex hull (`fit::convex_hull`); two hulls overlap exactly when
//! the union of their face half-spaces is feasible (`polytope::halfspaces_meet`, an f64
//! linear program). A near-miss pose puts a second rotated copy along a random direction
//! just beyond touching: the touching distance is found by bisection on the exact test
//! (the set of overlapping offsets along a line is an interval, so bisection is valid),
//! then a gap uniform in (0, 25 %] of the shapes' mean bounding radius is added. The
//! false-positive rate is the share of those (exactly disjoint) poses that the volume
//! test calls overlapping. The same poses moved 2 % of the radius *inside* touching must
//! all be called overlapping: a miss there is a bound that does not contain its shape.

use crate::plot::{self, Chart, Series};
use crate::table::{percent, sig, Table};
use crate::timing::ns_per_call;
use crate::{Progress, Report, ReportConfig, ReportError};
use glam::{DVec3, Quat, Vec3};
use impact_narrow::polytope::halfspaces_meet;
use impact_narrow::{
    fit, Aabb, Capsule, Kdop, Kdop14, Kdop18, Kdop26, Kdop6, Obb, Overlaps, Pose, Ray, RayCast,
    ShapeError, Sphere, Volume,
};
use impact_testkit::Rng;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// A bounding volume kind, with the fit that makes it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Ritter's approximate ball.
    SphereRitter,
    /// Welzl's minimum ball.
    Sphere,
    /// Axis-aligned box.
    Aabb,
    /// Oriented box (PCA + minimum-area rectangle).
    Obb,
    /// Capsule.
    Capsule,
    /// 6-DOP.
    Kdop6,
    /// 14-DOP.
    Kdop14,
    /// 18-DOP.
    Kdop18,
    /// 26-DOP.
    Kdop26,
}

impl Kind {
    /// Every kind, in table order.
    pub const ALL: [Kind; 9] = [
        Kind::SphereRitter,
        Kind::Sphere,
        Kind::Aabb,
        Kind::Obb,
        Kind::Capsule,
        Kind::Kdop6,
        Kind::Kdop14,
        Kind::Kdop18,
        Kind::Kdop26,
    ];

    /// Name used in tables and plots.
    pub fn name(self) -> &'static str {
        match self {
            Kind::SphereRitter => "sphere (Ritter)",
            Kind::Sphere => "sphere (Welzl)",
            Kind::Aabb => "AABB",
            Kind::Obb => "OBB",
            Kind::Capsule => "capsule",
            Kind::Kdop6 => "6-DOP",
            Kind::Kdop14 => "14-DOP",
            Kind::Kdop18 => "18-DOP",
            Kind::Kdop26 => "26-DOP",
        }
    }

    /// Bytes of the value type (`size_of`).
    pub fn bytes(self) -> usize {
        use std::mem::size_of;
        match self {
            Kind::SphereRitter | Kind::Sphere => size_of::<Sphere>(),
            Kind::Aabb => size_of::<Aabb>(),
            Kind::Obb => size_of::<Obb>(),
            Kind::Capsule => size_of::<Capsule>(),
            Kind::Kdop6 => size_of::<Kdop6>(),
            Kind::Kdop14 => size_of::<Kdop14>(),
            Kind::Kdop18 => size_of::<Kdop18>(),
            Kind::Kdop26 => size_of::<Kdop26>(),
        }
    }

    /// The kind's fit to `points`.
    pub(crate) fn fit(self, points: &[Vec3]) -> Result<Volume, ShapeError> {
        Ok(match self {
            Kind::SphereRitter => Volume::Sphere(fit::sphere_ritter(points)?),
            Kind::Sphere => Volume::Sphere(fit::sphere(points)?),
            Kind::Aabb => Volume::Aabb(fit::aabb(points)?),
            Kind::Obb => Volume::Obb(fit::obb(points)?),
            Kind::Capsule => Volume::Capsule(fit::capsule(points)?),
            Kind::Kdop6 => Volume::Kdop6(fit::kdop(points)?),
            Kind::Kdop14 => Volume::Kdop14(fit::kdop(points)?),
            Kind::Kdop18 => Volume::Kdop18(fit::kdop(points)?),
            Kind::Kdop26 => Volume::Kdop26(fit::kdop(points)?),
        })
    }

    /// The kind's cheap update after `pose` moves the shape (`hull` = its hull vertices
    /// before the move): transform a sphere's centre, an OBB's axes, a capsule's segment;
    /// re-bound an AABB from its own corners (Arvo); refit a k-DOP from the moved hull
    /// vertices (re-bounding its own polytope is looser, see the re-bound table).
    pub(crate) fn update(self, v: &Volume, hull: &[Vec3], pose: &Pose) -> Volume {
        let moved = || hull.iter().map(|&p| pose.transform_point(p));
        match *v {
            Volume::Sphere(s) => Volume::Sphere(s.transformed(pose)),
            Volume::Aabb(b) => Volume::Aabb(b.transformed(pose)),
            Volume::Obb(o) => Volume::Obb(o.transformed(pose)),
            Volume::Capsule(c) => Volume::Capsule(c.transformed(pose)),
            Volume::Kdop6(k) => Volume::Kdop6(Kdop::from_points(moved()).unwrap_or(k)),
            Volume::Kdop14(k) => Volume::Kdop14(Kdop::from_points(moved()).unwrap_or(k)),
            Volume::Kdop18(k) => Volume::Kdop18(Kdop::from_points(moved()).unwrap_or(k)),
            Volume::Kdop26(k) => Volume::Kdop26(Kdop::from_points(moved()).unwrap_or(k)),
        }
    }
}

/// The volume enclosed by `v`.
pub(crate) fn volume_of(v: &Volume) -> f32 {
    match v {
        Volume::Sphere(s) => s.volume(),
        Volume::Aabb(b) => b.volume(),
        Volume::Obb(o) => o.volume(),
        Volume::Capsule(c) => c.volume(),
        Volume::Kdop6(k) => k.volume(),
        Volume::Kdop14(k) => k.volume(),
        Volume::Kdop18(k) => k.volume(),
        Volume::Kdop26(k) => k.volume(),
    }
}

/// `v` moved by `t` (exact for spheres, boxes and capsules; conservative for k-DOPs).
pub(crate) fn translated(v: &Volume, t: Vec3) -> Volume {
    match *v {
        Volume::Sphere(s) => Volume::Sphere(Sphere {
            center: s.center + t,
            ..s
        }),
        Volume::Aabb(b) => Volume::Aabb(Aabb {
            min: b.min + t,
            max: b.max + t,
        }),
        Volume::Obb(o) => Volume::Obb(Obb {
            center: o.center + t,
            ..o
        }),
        Volume::Capsule(c) => Volume::Capsule(Capsule {
            a: c.a + t,
            b: c.b + t,
            ..c
        }),
        Volume::Kdop6(k) => Volume::Kdop6(k.translated(t)),
        Volume::Kdop14(k) => Volume::Kdop14(k.translated(t)),
        Volume::Kdop18(k) => Volume::Kdop18(k.translated(t)),
        Volume::Kdop26(k) => Volume::Kdop26(k.translated(t)),
    }
}

/// A volume type that can be taken out of the [`Volume`] enum, with the tests timed.
trait Typed: Copy + Overlaps<Self> + RayCast {
    fn from_volume(v: &Volume) -> Option<Self>;
}

macro_rules! typed {
    ($($t:ident),*) => {$(
        impl Typed for $t {
            fn from_volume(v: &Volume) -> Option<Self> {
                match v {
                    Volume::$t(x) => Some(*x),
                    _ => None,
                }
            }
        }
    )*};
}
typed!(Sphere, Aabb, Obb, Capsule, Kdop6, Kdop14, Kdop18, Kdop26);

/// Something measured on one concrete volume type.
trait Measure {
    fn on<T: Typed>(&self) -> f64;
}

/// `m` run on the concrete type of `kind`: the volumes are taken out of the enum first,
/// so the pair's own function is what is timed, not the dispatch.
fn on_kind(kind: Kind, m: &impl Measure) -> f64 {
    match kind {
        Kind::SphereRitter | Kind::Sphere => m.on::<Sphere>(),
        Kind::Aabb => m.on::<Aabb>(),
        Kind::Obb => m.on::<Obb>(),
        Kind::Capsule => m.on::<Capsule>(),
        Kind::Kdop6 => m.on::<Kdop6>(),
        Kind::Kdop14 => m.on::<Kdop14>(),
        Kind::Kdop18 => m.on::<Kdop18>(),
        Kind::Kdop26 => m.on::<Kdop26>(),
    }
}

/// ns per overlap test over the pairs.
struct OverlapTime<'a>(&'a [(Volume, Volume)], Duration);

impl Measure for OverlapTime<'_> {
    fn on<T: Typed>(&self) -> f64 {
        let pairs: Vec<(T, T)> = self
            .0
            .iter()
            .filter_map(|(a, b)| Some((T::from_volume(a)?, T::from_volume(b)?)))
            .collect();
        time_overlaps(self.1, &pairs)
    }
}

/// ns per ray test over the rays.
struct RayTime<'a>(&'a [(Volume, Ray)], Duration);

impl Measure for RayTime<'_> {
    fn on<T: Typed>(&self) -> f64 {
        let items: Vec<(T, Ray)> = self
            .0
            .iter()
            .filter_map(|(v, r)| Some((T::from_volume(v)?, *r)))
            .collect();
        time_rays(self.1, &items)
    }
}

fn time_overlaps<T: Overlaps<T>>(budget: Duration, pairs: &[(T, T)]) -> f64 {
    if pairs.is_empty() {
        return f64::NAN;
    }
    ns_per_call(budget, || {
        let mut hits = 0u32;
        for (a, b) in black_box(pairs) {
            hits += u32::from(a.overlaps(b));
        }
        hits
    }) / pairs.len() as f64
}

fn time_rays<T: RayCast>(budget: Duration, items: &[(T, Ray)]) -> f64 {
    if items.is_empty() {
        return f64::NAN;
    }
    ns_per_call(budget, || {
        let mut hits = 0u32;
        for (v, r) in black_box(items) {
            hits += u32::from(v.ray_cast(r, f32::INFINITY).is_some());
        }
        hits
    }) / items.len() as f64
}

/// One row of the bounding-volume table (over every shape and rotation).
#[derive(Clone, Debug, PartialEq)]
pub struct VolumeRow {
    /// The volume kind.
    pub kind: Kind,
    /// `size_of` the value type.
    pub bytes: usize,
    /// ns per volume–volume overlap test (the pair's own function) on near-miss poses.
    pub overlap_ns: f64,
    /// ns per ray test (rays aimed near the volume, about half hitting).
    pub ray_ns: f64,
    /// ns to fit the volume to a shape's points (mean over shapes).
    pub fit_ns: f64,
    /// ns of the kind's update after a rotation ([`Kind::update`]).
    pub rebound_ns: f64,
    /// Mean ρ over shapes and rotations.
    pub rho_mean: f64,
    /// Smallest ρ over shapes and rotations.
    pub rho_worst: f64,
    /// Share of exactly disjoint near-miss poses the volume test calls overlapping.
    pub false_positive_rate: f64,
    /// Poses 2 % inside touching the volume test called disjoint (must be 0).
    pub false_negatives: usize,
}

/// ρ of every kind on one shape, per rotation.
#[derive(Clone, Debug, PartialEq)]
pub struct ShapeRow {
    /// The shape's file stem.
    pub shape: String,
    /// Points used.
    pub points: usize,
    /// `rho[k][r]`: ρ of `Kind::ALL[k]` under rotation `r`.
    pub rho: Vec<Vec<f64>>,
}

/// A re-bounding strategy after a rotation.
#[derive(Clone, Debug, PartialEq)]
pub struct ReboundRow {
    /// What is re-bounded and how.
    pub strategy: &'static str,
    /// ns per update (mean over shapes).
    pub ns: f64,
    /// Mean ρ of the result.
    pub rho_mean: f64,
}

/// Free-text facts the section states.
#[derive(Clone, Debug, Default)]
pub(crate) struct Notes {
    pub shapes: Vec<(String, usize, usize, usize)>,
    pub poses: usize,
    /// Unions of 2 and 3 volumes of each kind, next to the single volumes.
    pub unions: Vec<UnionRow>,
}

/// A union of several volumes of one kind (multiple bounding volumes: the points split
/// by PCA, each part fitted on its own), over every shape and rotation.
#[derive(Clone, Debug, PartialEq)]
pub struct UnionRow {
    /// The volume kind.
    pub kind: Kind,
    /// How many volumes.
    pub parts: usize,
    /// Mean ρ = v(hull) / Σ v(part volumes) (overlaps of the parts counted twice, so a
    /// lower bound of the union's ρ).
    pub rho_mean: f64,
    /// Smallest ρ.
    pub rho_worst: f64,
    /// Share of the exactly disjoint near-miss poses where some volume of one union
    /// meets some volume of the other.
    pub false_positive_rate: f64,
}

pub(crate) struct Measured {
    pub rows: Vec<VolumeRow>,
    pub shapes: Vec<ShapeRow>,
    pub rebound: Vec<ReboundRow>,
    pub notes: Notes,
}

/// The shape under one rotation: its hull's vertices and face planes, the hull's box,
/// and every kind fitted to the rotated points.
struct Rotated {
    points: Vec<Vec3>,
    hull: Vec<Vec3>,
    planes: Vec<(DVec3, f64)>,
    lo: DVec3,
    hi: DVec3,
    volumes: Vec<Volume>,
}

struct Shape {
    name: String,
    points: Vec<Vec3>,
    hull_volume: f64,
    radius: f32,
    rotated: Vec<Rotated>,
}

pub(crate) fn work_units(config: &ReportConfig) -> u64 {
    // Per shape: fitting under each rotation, then the near-miss poses; then timing.
    5 * (config.rotations as u64 + 1) + 3
}

fn load_shapes(config: &ReportConfig) -> Result<Vec<(String, Vec<Vec3>)>, ReportError> {
    let dir = &config.shapes_dir;
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| ReportError::Io(dir.clone(), e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "xyz"))
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(ReportError::Input(format!(
            "no .xyz point sets in {}",
            dir.display()
        )));
    }
    files
        .iter()
        .map(|path| {
            let text =
                std::fs::read_to_string(path).map_err(|e| ReportError::Io(path.clone(), e))?;
            let points = fit::parse_points(&text)
                .map_err(|e| ReportError::Input(format!("{}: {e}", path.display())))?;
            let stride = config.point_stride.max(1);
            let points: Vec<Vec3> = points.into_iter().step_by(stride).collect();
            let name = path
                .file_stem()
                .unwrap_or_default()
                .to_string_lossy()
                .into_owned();
            Ok((name, points))
        })
        .collect()
}

fn input(e: ShapeError) -> ReportError {
    ReportError::Input(e.to_string())
}

/// Outward face planes (unit normal, offset) of a hull, in f64.
fn hull_planes(hull: &fit::ConvexHull) -> Vec<(DVec3, f64)> {
    let v = hull.vertices();
    hull.faces()
        .iter()
        .filter_map(|f| {
            let [a, b, c] = f.map(|i| v[i as usize].as_dvec3());
            let n = (b - a).cross(c - a);
            let len = n.length();
            (len > 0.0).then(|| (n / len, (n / len).dot(a)))
        })
        .collect()
}

fn shuffle<T>(v: &mut [T], rng: &mut Rng) {
    for i in (1..v.len()).rev() {
        let j = rng.below(i + 1);
        v.swap(i, j);
    }
}

fn rotate_shape(points: &[Vec3], q: Quat, rng: &mut Rng) -> Result<Rotated, ReportError> {
    let moved: Vec<Vec3> = points.iter().map(|&p| q * p).collect();
    let hull = fit::convex_hull(&moved).map_err(input)?;
    let mut planes = hull_planes(&hull);
    // Seidel's expected linear time needs a random constraint order.
    shuffle(&mut planes, rng);
    let b = fit::aabb(hull.vertices()).map_err(input)?;
    let volumes = Kind::ALL
        .iter()
        .map(|k| k.fit(&moved))
        .collect::<Result<Vec<_>, _>>()
        .map_err(input)?;
    Ok(Rotated {
        hull: hull.vertices().to_vec(),
        points: moved,
        planes,
        lo: b.min.as_dvec3(),
        hi: b.max.as_dvec3(),
        volumes,
    })
}

/// Whether hull `a` and hull `b` moved by `t` overlap (exact, closed).
fn hulls_overlap(a: &Rotated, b: &Rotated, t: DVec3, scratch: &mut Vec<(DVec3, f64)>) -> bool {
    let lo = a.lo.max(b.lo + t);
    let hi = a.hi.min(b.hi + t);
    if lo.cmpgt(hi).any() {
        return false;
    }
    scratch.clear();
    // Interleave the two (already shuffled) lists so that every prefix mixes both.
    let n = a.planes.len().max(b.planes.len());
    for i in 0..n {
        if let Some(&p) = a.planes.get(i) {
            scratch.push(p);
        }
        if let Some(&(nb, d)) = b.planes.get(i) {
            scratch.push((nb, d + nb.dot(t)));
        }
    }
    halfspaces_meet(lo, hi, scratch)
}

pub(crate) fn measure(config: &ReportConfig, progress: &Progress) -> Result<Measured, ReportError> {
    let budget = config.timing_budget;
    let mut rng = Rng::new(config.seed);
    let mut shapes = Vec::new();
    let mut notes = Notes::default();
    for (name, raw) in load_shapes(config)? {
        let n = raw.len() as f32;
        let centroid = raw.iter().copied().sum::<Vec3>() / n;
        let points: Vec<Vec3> = raw.iter().map(|&p| p - centroid).collect();
        let hull = fit::convex_hull(&points).map_err(input)?;
        let radius = points.iter().map(|p| p.length()).fold(0.0f32, f32::max);
        let mut rotated = Vec::new();
        for _ in 0..config.rotations.max(1) {
            let q = rng.rotation();
            rotated.push(rotate_shape(&points, q, &mut rng)?);
            progress.tick("bounding volumes: fitting");
        }
        notes.shapes.push((
            name.clone(),
            points.len(),
            hull.vertices().len(),
            hull.faces().len(),
        ));
        shapes.push(Shape {
            name,
            points,
            hull_volume: hull.volume() as f64,
            radius,
            rotated,
        });
    }

    // Tightness per shape, kind and rotation.
    let shape_rows: Vec<ShapeRow> = shapes
        .iter()
        .map(|s| ShapeRow {
            shape: s.name.clone(),
            points: s.points.len(),
            rho: (0..Kind::ALL.len())
                .map(|k| {
                    s.rotated
                        .iter()
                        .map(|r| s.hull_volume / volume_of(&r.volumes[k]) as f64)
                        .collect()
                })
                .collect(),
        })
        .collect();

    // Near-miss poses: (shape, rotation a, rotation b, offset outside, offset inside).
    let mut poses: Vec<(usize, usize, usize, Vec3, Vec3)> = Vec::new();
    let mut scratch = Vec::new();
    for (si, s) in shapes.iter().enumerate() {
        let nr = s.rotated.len();
        for _ in 0..config.near_miss_poses {
            let (ia, ib) = (rng.below(nr), rng.below(nr));
            let (a, b) = (&s.rotated[ia], &s.rotated[ib]);
            let d = rng.direction().as_dvec3();
            let (mut lo, mut hi) = (0.0f64, 2.0 * s.radius as f64 * 1.001 + 1e-6);
            for _ in 0..config.bisection_steps {
                let mid = 0.5 * (lo + hi);
                if hulls_overlap(a, b, d * mid, &mut scratch) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let gap = rng.range(0.0, 0.25).max(1e-3) as f64 * s.radius as f64;
            let outside = d * (hi + gap);
            let inside = d * (lo - 0.02 * s.radius as f64).max(0.0);
            // The bisection keeps `hi` disjoint and `lo` overlapping; re-check both ends
            // with the offsets actually used (rounded to f32).
            let (out32, in32) = (outside.as_vec3(), inside.as_vec3());
            if !hulls_overlap(a, b, out32.as_dvec3(), &mut scratch)
                && hulls_overlap(a, b, in32.as_dvec3(), &mut scratch)
            {
                poses.push((si, ia, ib, out32, in32));
            }
        }
        progress.tick("bounding volumes: near-miss poses");
    }
    notes.poses = poses.len();

    // Update (re-bound) poses: a random rotation about the centroid per shape.
    let moves: Vec<Pose> = (0..8)
        .map(|_| Pose {
            translation: Vec3::new(
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
            ),
            rotation: rng.rotation(),
        })
        .collect();

    let mut rows = Vec::new();
    for (k, &kind) in Kind::ALL.iter().enumerate() {
        // Volume-test verdicts on the near-miss poses.
        let (mut fp, mut fneg) = (0usize, 0usize);
        let mut pairs: Vec<(Volume, Volume)> = Vec::with_capacity(poses.len());
        for &(si, ia, ib, out, inside) in &poses {
            let s = &shapes[si];
            let a = s.rotated[ia].volumes[k];
            let b = s.rotated[ib].volumes[k];
            let b_out = translated(&b, out);
            if impact_narrow::overlaps(&a, &b_out) {
                fp += 1;
            }
            if !impact_narrow::overlaps(&a, &translated(&b, inside)) {
                fneg += 1;
            }
            pairs.push((a, b_out));
        }
        let overlap_ns = on_kind(kind, &OverlapTime(&pairs, budget));

        // Rays from 2.5 radii out towards a point within 0.8 radii of the centre.
        let mut rays: Vec<(Volume, Ray)> = Vec::new();
        for s in &shapes {
            for r in &s.rotated {
                for _ in 0..8 {
                    let origin = rng.direction() * 2.5 * s.radius;
                    let target = rng.direction() * rng.range(0.0, 0.8) * s.radius;
                    rays.push((r.volumes[k], Ray::new(origin, target - origin)));
                }
            }
        }
        let ray_ns = on_kind(kind, &RayTime(&rays, budget));

        // Fit and update times, on the first rotation of each shape.
        let mut fit_ns = 0.0;
        let mut rebound_ns = 0.0;
        for s in &shapes {
            let r = &s.rotated[0];
            let pts = &s.points;
            fit_ns += ns_per_call(budget, || kind.fit(black_box(pts)).ok());
            let v = r.volumes[k];
            let mut i = 0;
            rebound_ns += ns_per_call(budget, || {
                i = (i + 1) % moves.len();
                kind.update(black_box(&v), &r.hull, &moves[i])
            });
        }
        let ns = shapes.len() as f64;
        let all_rho: Vec<f64> = shape_rows.iter().flat_map(|s| s.rho[k].clone()).collect();
        rows.push(VolumeRow {
            kind,
            bytes: kind.bytes(),
            overlap_ns,
            ray_ns,
            fit_ns: fit_ns / ns,
            rebound_ns: rebound_ns / ns,
            rho_mean: all_rho.iter().sum::<f64>() / all_rho.len().max(1) as f64,
            rho_worst: all_rho.iter().copied().fold(f64::INFINITY, f64::min),
            false_positive_rate: fp as f64 / poses.len().max(1) as f64,
            false_negatives: fneg,
        });
        if k % 3 == 2 {
            progress.tick("bounding volumes: timing");
        }
    }

    notes.unions = unions(&shapes, &poses)?;
    let rebound = rebound_strategies(&shapes, &moves, budget);
    Ok(Measured {
        rows,
        shapes: shape_rows,
        rebound,
        notes,
    })
}

/// Unions of 2 and 3 volumes of every kind ([`impact_accel::fit_union`]) on the rotated
/// points: ρ and false positives on the same near-miss poses as the single volumes.
fn unions(
    shapes: &[Shape],
    poses: &[(usize, usize, usize, Vec3, Vec3)],
) -> Result<Vec<UnionRow>, ReportError> {
    let mut rows = Vec::new();
    for &kind in Kind::ALL.iter() {
        for parts in [2, 3] {
            let mut fitted: Vec<Vec<Vec<Volume>>> = Vec::with_capacity(shapes.len());
            let mut rho = Vec::new();
            for s in shapes {
                let mut per_rotation = Vec::with_capacity(s.rotated.len());
                for r in &s.rotated {
                    let u = impact_accel::fit_union(&r.points, parts, |p| kind.fit(p))
                        .map_err(input)?;
                    let v: f64 = u.iter().map(|v| volume_of(v) as f64).sum();
                    rho.push(s.hull_volume / v);
                    per_rotation.push(u);
                }
                fitted.push(per_rotation);
            }
            let fp = poses
                .iter()
                .filter(|&&(si, ia, ib, out, _)| {
                    let (a, b) = (&fitted[si][ia], &fitted[si][ib]);
                    a.iter().any(|x| {
                        b.iter()
                            .any(|y| impact_narrow::overlaps(x, &translated(y, out)))
                    })
                })
                .count();
            rows.push(UnionRow {
                kind,
                parts,
                rho_mean: rho.iter().sum::<f64>() / rho.len().max(1) as f64,
                rho_worst: rho.iter().copied().fold(f64::INFINITY, f64::min),
                false_positive_rate: fp as f64 / poses.len().max(1) as f64,
            });
        }
    }
    Ok(rows)
}

/// AABB and k-DOP updates after a rotation, cheap against refit: time and mean ρ.
fn rebound_strategies(shapes: &[Shape], moves: &[Pose], budget: Duration) -> Vec<ReboundRow> {
    fn row(
        strategy: &'static str,
        shapes: &[Shape],
        moves: &[Pose],
        budget: Duration,
        k: usize,
        f: impl Fn(&Volume, &[Vec3], &Pose) -> Volume,
    ) -> ReboundRow {
        let (mut ns, mut rho, mut n) = (0.0, 0.0, 0.0);
        for s in shapes {
            let r = &s.rotated[0];
            let v = r.volumes[k];
            let mut i = 0;
            ns += ns_per_call(budget, || {
                i = (i + 1) % moves.len();
                f(black_box(&v), &r.hull, &moves[i])
            });
            for m in moves {
                rho += s.hull_volume / volume_of(&f(&v, &r.hull, m)) as f64;
                n += 1.0;
            }
        }
        ReboundRow {
            strategy,
            ns: ns / shapes.len() as f64,
            rho_mean: rho / n,
        }
    }
    let refit_aabb = |_: &Volume, hull: &[Vec3], p: &Pose| {
        Volume::Aabb(
            Aabb::from_points(hull.iter().map(|&v| p.transform_point(v))).unwrap_or(Aabb {
                min: Vec3::ZERO,
                max: Vec3::ZERO,
            }),
        )
    };
    let own_polytope = |v: &Volume, _: &[Vec3], p: &Pose| match v {
        Volume::Kdop14(k) => Volume::Kdop14(k.rebound(p)),
        Volume::Kdop26(k) => Volume::Kdop26(k.rebound(p)),
        other => *other,
    };
    let k14 = 6;
    let k26 = 8;
    vec![
        row(
            "AABB: corners of the old box (Arvo)",
            shapes,
            moves,
            budget,
            2,
            |v, h, p| Kind::Aabb.update(v, h, p),
        ),
        row(
            "AABB: refit from the hull vertices",
            shapes,
            moves,
            budget,
            2,
            refit_aabb,
        ),
        row(
            "14-DOP: vertices of its own polytope",
            shapes,
            moves,
            budget,
            k14,
            own_polytope,
        ),
        row(
            "14-DOP: refit from the hull vertices",
            shapes,
            moves,
            budget,
            k14,
            |v, h, p| Kind::Kdop14.update(v, h, p),
        ),
        row(
            "26-DOP: vertices of its own polytope",
            shapes,
            moves,
            budget,
            k26,
            own_polytope,
        ),
        row(
            "26-DOP: refit from the hull vertices",
            shapes,
            moves,
            budget,
            k26,
            |v, h, p| Kind::Kdop26.update(v, h, p),
        ),
    ]
}

pub(crate) fn pareto_plot(rows: &[VolumeRow], dir: &Path) -> Result<PathBuf, ReportError> {
    let series: Vec<Series> = rows
        .iter()
        .map(|r| Series {
            name: r.kind.name().into(),
            points: vec![(r.overlap_ns, 100.0 * r.false_positive_rate)],
        })
        .collect();
    let labels: Vec<(String, f64, f64)> = rows
        .iter()
        .map(|r| {
            (
                format!("  {}", r.kind.name()),
                r.overlap_ns,
                100.0 * r.false_positive_rate,
            )
        })
        .collect();
    plot::draw(
        dir,
        &Chart {
            file: "volumes_pareto.svg",
            title: "Bounding volumes: false positives against test cost",
            x_label: "ns per overlap test (log)",
            y_label: "false positives on near misses (%)",
            log_x: true,
            log_y: false,
            lines: false,
            // Each point carries its name.
            legend: None,
        },
        &series,
        &labels,
    )
}

/// The kinds on the Pareto front: no other kind is both faster and has fewer false
/// positives.
fn pareto_front(rows: &[VolumeRow]) -> Vec<&'static str> {
    rows.iter()
        .filter(|r| {
            !rows.iter().any(|o| {
                o.overlap_ns <= r.overlap_ns
                    && o.false_positive_rate <= r.false_positive_rate
                    && (o.overlap_ns < r.overlap_ns
                        || o.false_positive_rate < r.false_positive_rate)
            })
        })
        .map(|r| r.kind.name())
        .collect()
}

pub(crate) fn section(config: &ReportConfig, r: &Report, notes: &Notes) -> String {
    let mut s = String::from("## 1. Bounding volumes\n\n");
    let shapes: Vec<String> = notes
        .shapes
        .iter()
        .map(|(n, p, v, f)| format!("{n} ({p} points, hull {v} vertices / {f} faces)"))
        .collect();
    s.push_str(&format!(
        "Shapes: {}. Each is centred on its centroid and fitted under {} random rotations \
         (`impact_narrow::fit`). ρ = v(hull) / v(volume) over shapes × rotations. Overlap \
         and ray times are the pair's own typed function (no enum dispatch), over the \
         near-miss poses and over rays from 2.5 radii towards the shape; fit time is the \
         fit to the whole point set; re-bound is the kind's update after a random \
         rotation (sphere: move the centre; AABB: bound the rotated old box; OBB: rotate \
         the axes; capsule: move the segment; k-DOP: refit from the hull vertices). \
         False positives: {} near-miss poses (a rotated copy of the same shape pushed \
         out of contact by bisection on the exact hull–hull test, then 0–25 % of the \
         radius further), the share the volume test calls overlapping; the same poses \
         2 % of the radius inside contact are all called overlapping by every volume \
         (the last column counts the exceptions).\n\n",
        shapes.join(", "),
        config.rotations,
        notes.poses
    ));
    let mut t = Table::new(&[
        "volume",
        "bytes",
        "overlap ns",
        "ray ns",
        "fit µs",
        "re-bound ns",
        "ρ mean",
        "ρ worst",
        "false positives",
        "misses inside",
    ]);
    for v in &r.volumes {
        t.row(vec![
            v.kind.name().into(),
            v.bytes.to_string(),
            sig(v.overlap_ns),
            sig(v.ray_ns),
            sig(v.fit_ns / 1e3),
            sig(v.rebound_ns),
            format!("{:.3}", v.rho_mean),
            format!("{:.3}", v.rho_worst),
            percent(v.false_positive_rate),
            v.false_negatives.to_string(),
        ]);
    }
    s.push_str(&t.render());
    s.push_str(&format!(
        "![false positives against ns per test](volumes_pareto.svg)\n\nPareto front \
         (no other volume is both faster and has fewer false positives): {}.\n\n",
        pareto_front(&r.volumes).join(", ")
    ));

    if !notes.unions.is_empty() {
        s.push_str(
            "Multiple bounding volumes: the same points split by PCA into 2 or 3 parts \
             (`impact_accel::fit_union`: the part with the largest spread cut at the median \
             of its principal axis), each part fitted on its own; ρ = v(hull) / Σ v(parts) \
             (a lower bound: where parts overlap their volume counts twice), false \
             positives on the same near-miss poses (some part of one union meets some \
             part of the other). A union bounds the points, not their hull, so it can be \
             tighter than the hull (ρ > 1) on concave shapes.\n\n",
        );
        let mut t = Table::new(&[
            "volume",
            "ρ mean ×1",
            "×2",
            "×3",
            "ρ worst ×1",
            "×2",
            "×3",
            "false positives ×1",
            "×2",
            "×3",
        ]);
        for v in &r.volumes {
            let u = |n: usize| {
                notes
                    .unions
                    .iter()
                    .find(|u| u.kind == v.kind && u.parts == n)
            };
            let cell = |n: usize, f: &dyn Fn(&UnionRow) -> String| u(n).map_or("–".into(), f);
            t.row(vec![
                v.kind.name().into(),
                format!("{:.3}", v.rho_mean),
                cell(2, &|u| format!("{:.3}", u.rho_mean)),
                cell(3, &|u| format!("{:.3}", u.rho_mean)),
                format!("{:.3}", v.rho_worst),
                cell(2, &|u| format!("{:.3}", u.rho_worst)),
                cell(3, &|u| format!("{:.3}", u.rho_worst)),
                percent(v.false_positive_rate),
                cell(2, &|u| percent(u.false_positive_rate)),
                cell(3, &|u| percent(u.false_positive_rate)),
            ]);
        }
        s.push_str(&t.render());
    }

    let find = |k: Kind| r.volumes.iter().find(|v| v.kind == k);
    if let (Some(aabb), Some(k6)) = (find(Kind::Aabb), find(Kind::Kdop6)) {
        s.push_str(&format!(
            "The 6-DOP is the AABB as a shape (same ρ, same false positives), but its test \
             costs {:.0}× the AABB's: every k-DOP pair goes through the general path (an \
             f64 slab system with per-volume tolerances, then the exact LP when the slabs \
             do not decide), which pays off only with the diagonal slabs.\n\n",
            k6.overlap_ns / aabb.overlap_ns
        ));
    }
    s.push_str("ρ per shape (mean over the rotations; worst in parentheses):\n\n");
    let mut head = vec!["shape"];
    head.extend(Kind::ALL.iter().map(|k| k.name()));
    let mut t = Table::new(&head);
    for row in &r.shapes {
        let mut cells = vec![row.shape.clone()];
        for rho in &row.rho {
            let mean = rho.iter().sum::<f64>() / rho.len().max(1) as f64;
            let worst = rho.iter().copied().fold(f64::INFINITY, f64::min);
            cells.push(format!("{mean:.3} ({worst:.3})"));
        }
        t.row(cells);
    }
    s.push_str(&t.render());

    s.push_str("Re-bounding after a rotation: the cheap update against a refit.\n\n");
    let mut t = Table::new(&["strategy", "ns", "ρ mean after"]);
    for row in &r.rebound {
        t.row(vec![
            row.strategy.into(),
            sig(row.ns),
            format!("{:.3}", row.rho_mean),
        ]);
    }
    s.push_str(&t.render());
    let pick = |a: usize, b: usize| -> String {
        let (x, y) = (&r.rebound[a], &r.rebound[b]);
        format!(
            "{} costs {:.1}× the time of {} and gives ρ {:.3} instead of {:.3}",
            y.strategy,
            y.ns / x.ns,
            x.strategy,
            y.rho_mean,
            x.rho_mean
        )
    };
    if r.rebound.len() >= 6 {
        s.push_str(&format!(
            "{}; {}. A fresh fit is always at least as tight; the cheap update is what \
             a hierarchy can afford per node per frame.\n\n",
            pick(0, 1),
            pick(4, 5)
        ));
    }
    s
}
