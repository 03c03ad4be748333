//! 3D convex hull: incremental, in f64, with a tolerance at the input's f32 precision.

use super::check_points;
use super::linalg::{point_covariance, surface_covariance, symmetric_eigenvectors};
use crate::error::{non_negative, ShapeError};
use glam::{DMat3, DVec3, Vec3};
use std::collections::HashMap;

/// The convex hull of a point set: its vertices (a subset of the input) and outward,
/// counter-clockwise triangles.
///
/// A flat, collinear or single-point set has a hull with no faces and zero volume; its
/// vertices are then all the input points.
#[derive(Clone, Debug, PartialEq)]
pub struct ConvexHull {
    vertices: Vec<Vec3>,
    faces: Vec<[u32; 3]>,
    volume: f64,
}

impl ConvexHull {
    /// The hull's vertices, in input order.
    pub fn vertices(&self) -> &[Vec3] {
        &self.vertices
    }

    /// Triangles indexing [`vertices`](Self::vertices), counter-clockwise seen from outside.
    pub fn faces(&self) -> &[[u32; 3]] {
        &self.faces
    }

    /// Whether the hull has no interior (all points on one plane or line).
    pub fn is_flat(&self) -> bool {
        self.faces.is_empty()
    }

    /// Enclosed volume, summed in f64 as signed tetrahedra from one vertex (exact for the
    /// triangulated hull up to f64 rounding).
    pub fn volume(&self) -> f32 {
        self.volume as f32
    }

    /// ρ = v(hull) / v(bound): see [`super::tightness`].
    pub fn tightness(&self, bound_volume: f32) -> Result<f32, ShapeError> {
        non_negative(bound_volume, "bound volume")?;
        if bound_volume == 0.0 {
            // A flat bound of flat points is as tight as it gets; of solid points it is no
            // bound at all (ρ = ∞, never NaN).
            return Ok(if self.volume == 0.0 {
                1.0
            } else {
                f32::INFINITY
            });
        }
        Ok((self.volume / bound_volume as f64) as f32)
    }

    /// The vertices in f64 and the principal axes (columns, by decreasing variance) of
    /// the hull surface — or of the points, for a flat hull.
    pub(crate) fn principal_axes(&self) -> (Vec<DVec3>, DMat3) {
        let q: Vec<DVec3> = self.vertices.iter().map(|v| v.as_dvec3()).collect();
        let (_, covariance) =
            surface_covariance(&q, &self.faces).unwrap_or_else(|| point_covariance(&q));
        (q, symmetric_eigenvectors(covariance))
    }
}

/// The convex hull of the points.
///
/// Incremental construction with **exact** orientation tests: the points are snapped to
/// an integer grid of 2²⁴ steps across their bounding box (a move of at most 3·10⁻⁸ of
/// the box size, below f32 resolution of the box), after which every predicate is an
/// exact `i128` determinant — no tolerance to tune, no sliver or fold from rounding.
/// Points wait in the conflict list of one face they see (quickhull's outside sets,
/// Barber, Dobkin, Huhdanpaa 1996); each step adds the farthest point of a face's list,
/// so extreme points come first and most others are found inside early and dropped.
/// A face is visible from a new point if the point is strictly above its plane (a point
/// outside a convex polytope is strictly above at least one facet, so in-plane points
/// never need adding). The visible faces are removed and the horizon fanned to the new
/// point; where the point is collinear with a horizon edge, that fan triangle would have
/// zero area, so the coplanar face behind the edge is removed too (the vertex the point
/// passes drops out of the hull).
/// The volume is summed in f64 from the original coordinates.
///
/// Errors: an empty set or a non-finite coordinate.
///
/// ```
/// use impact_narrow::fit;
/// use glam::Vec3;
/// let tet = [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z, Vec3::splat(0.1)];
/// let hull = fit::convex_hull(&tet).unwrap();
/// assert_eq!((hull.vertices().len(), hull.faces().len()), (4, 4));
/// assert!((hull.volume() - 1.0 / 6.0).abs() < 1e-7);
/// ```
pub fn convex_hull(points: &[Vec3]) -> Result<ConvexHull, ShapeError> {
    check_points(points)?;
    let grid = snap_to_grid(points);
    let flat = || ConvexHull {
        vertices: points.to_vec(),
        faces: Vec::new(),
        volume: 0.0,
    };
    let Some(simplex) = initial_simplex(&grid) else {
        return Ok(flat());
    };
    let mut hull = Builder::new(&grid, simplex);
    hull.run();
    Ok(hull.finish(points))
}

/// Integer coordinates: 2²⁴ steps across the largest side of the bounding box, so that
/// determinants of differences fit `i128` exactly (differences < 2²⁶, triple products
/// < 2⁸¹, the in-plane test's degree-4 products < 2¹⁰⁷).
fn snap_to_grid(points: &[Vec3]) -> Vec<[i64; 3]> {
    let (lo, hi) = points
        .iter()
        .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p.as_dvec3()), hi.max(p.as_dvec3()))
        });
    let center = (lo + hi) * 0.5;
    let extent = (hi - lo).max_element();
    let step = if extent > 0.0 {
        extent / (1u64 << 24) as f64
    } else {
        1.0
    };
    points
        .iter()
        .map(|p| {
            ((p.as_dvec3() - center) / step)
                .round()
                .to_array()
                .map(|c| c as i64)
        })
        .collect()
}

type I3 = [i128; 3];

fn sub(a: [i64; 3], b: [i64; 3]) -> I3 {
    [0, 1, 2].map(|k| (a[k] - b[k]) as i128)
}

fn cross(u: I3, v: I3) -> I3 {
    [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ]
}

fn dot(u: I3, v: I3) -> i128 {
    u[0] * v[0] + u[1] * v[1] + u[2] * v[2]
}

/// Four points spanning a tetrahedron (far apart, for a well-shaped start), or `None`
/// if every point lies on one plane.
fn initial_simplex(g: &[[i64; 3]]) -> Option<[usize; 4]> {
    let arg_max = |key: &dyn Fn([i64; 3]) -> i128| {
        (0..g.len()).fold(0, |best, i| if key(g[i]) > key(g[best]) { i } else { best })
    };
    let a = arg_max(&|v| -(v[0] as i128));
    let b = arg_max(&|v| dot(sub(v, g[a]), sub(v, g[a])));
    let ab = sub(g[b], g[a]);
    let c = arg_max(&|v| {
        let n = cross(ab, sub(v, g[a]));
        dot(n, n)
    });
    let n = cross(ab, sub(g[c], g[a]));
    if n == [0; 3] {
        return None;
    }
    let d = arg_max(&|v| dot(n, sub(v, g[a])).abs());
    (dot(n, sub(g[d], g[a])) != 0).then_some([a, b, c, d])
}

struct Face {
    v: [usize; 3],
    /// Exact (unnormalised) outward normal.
    normal: I3,
    /// The same normal in f64, also exact: its components are differences of products
    /// of integers below 2²⁴, so they need at most 50 bits.
    normal_f64: DVec3,
    alive: bool,
}

struct Builder<'a> {
    g: &'a [[i64; 3]],
    faces: Vec<Face>,
    /// Per face: the not-yet-added points that see it (each point in one list only).
    conflicts: Vec<Vec<usize>>,
    /// Directed edge `a → b` (counter-clockwise in its face) to that face. Looked up only,
    /// never iterated, so its order cannot leak into the result.
    edges: HashMap<(usize, usize), usize>,
}

impl<'a> Builder<'a> {
    fn new(g: &'a [[i64; 3]], [a, b, c, d]: [usize; 4]) -> Self {
        let mut builder = Builder {
            g,
            faces: Vec::new(),
            conflicts: Vec::new(),
            edges: HashMap::new(),
        };
        // Orient the base (a, b, c) away from d; the sides follow from it.
        let up = dot(cross(sub(g[b], g[a]), sub(g[c], g[a])), sub(g[d], g[a]));
        let (b, c) = if up > 0 { (c, b) } else { (b, c) };
        for f in [[a, b, c], [a, d, b], [b, d, c], [c, d, a]] {
            builder.push(f);
        }
        let simplex = [a, b, c, d];
        let rest: Vec<usize> = (0..g.len()).filter(|i| !simplex.contains(i)).collect();
        builder.assign(&rest, 0..4);
        builder
    }

    fn push(&mut self, v: [usize; 3]) -> usize {
        let g = self.g;
        let normal = cross(sub(g[v[1]], g[v[0]]), sub(g[v[2]], g[v[0]]));
        let id = self.faces.len();
        self.faces.push(Face {
            v,
            normal,
            normal_f64: DVec3::from_array(normal.map(|x| x as f64)),
            alive: true,
        });
        self.conflicts.push(Vec::new());
        for k in 0..3 {
            self.edges.insert((v[k], v[(k + 1) % 3]), id);
        }
        id
    }

    /// Puts each point in the list of the first face in `faces` it sees; points that see
    /// none are inside the hull for good.
    fn assign(&mut self, points: &[usize], faces: std::ops::Range<usize>) {
        for &i in points {
            if let Some(f) = faces.clone().find(|&f| self.sees(f, i)) {
                self.conflicts[f].push(i);
            }
        }
    }

    /// Height of point `i` over face `f`'s plane in f64 (times the normal's length).
    fn height(&self, f: usize, i: usize) -> (f64, DVec3) {
        let face = &self.faces[f];
        let (p, o) = (self.g[i], self.g[face.v[0]]);
        let d = DVec3::new(
            (p[0] - o[0]) as f64,
            (p[1] - o[1]) as f64,
            (p[2] - o[2]) as f64,
        );
        (face.normal_f64.dot(d), d)
    }

    /// Strictly above face `f`'s plane (exact). The f64 height decides unless it is
    /// within its rounding bound of zero (a static filter, as in Shewchuk's predicates):
    /// the inputs are exact in f64, only the three products and two sums round, by at
    /// most 3 ulps of the sum of the products' magnitudes. Only then is `i128` needed.
    fn sees(&self, f: usize, i: usize) -> bool {
        let (h, d) = self.height(f, i);
        let bound = 4.0 * f64::EPSILON * (self.faces[f].normal_f64 * d).abs().element_sum();
        if h.abs() > bound {
            return h > 0.0;
        }
        let face = &self.faces[f];
        dot(face.normal, sub(self.g[i], self.g[face.v[0]])) > 0
    }

    /// Edges of removed faces whose neighbour stays, in the removal order.
    fn horizon(&self, removed: &[usize]) -> Vec<(usize, usize)> {
        let mut horizon = Vec::new();
        for &f in removed {
            let v = self.faces[f].v;
            for e in 0..3 {
                let (a, b) = (v[e], v[(e + 1) % 3]);
                if let Some(&n) = self.edges.get(&(b, a)) {
                    if self.faces[n].alive {
                        horizon.push((a, b));
                    }
                }
            }
        }
        horizon
    }

    /// Adds the farthest point of each face's conflict list until all lists are empty.
    /// New faces are appended, so one pass in face order reaches them all.
    fn run(&mut self) {
        let mut f = 0;
        while f < self.faces.len() {
            if !self.faces[f].alive || self.conflicts[f].is_empty() {
                f += 1;
                continue;
            }
            let far = self.conflicts[f]
                .iter()
                .copied()
                .fold(None, |best: Option<(usize, f64)>, i| {
                    let h = self.height(f, i).0;
                    match best {
                        Some((_, bh)) if bh >= h => best,
                        _ => Some((i, h)),
                    }
                })
                .map(|(i, _)| i)
                .expect("non-empty list");
            self.add(far, f);
        }
    }

    /// Adds point `i`, which sees face `seed`.
    fn add(&mut self, i: usize, seed: usize) {
        // The faces a point outside a convex polytope sees form a connected patch: walk it.
        let mut removed = vec![seed];
        self.faces[seed].alive = false;
        let mut k = 0;
        while k < removed.len() {
            let v = self.faces[removed[k]].v;
            for e in 0..3 {
                let Some(&n) = self.edges.get(&(v[(e + 1) % 3], v[e])) else {
                    continue;
                };
                if self.faces[n].alive && self.sees(n, i) {
                    self.faces[n].alive = false;
                    removed.push(n);
                }
            }
            k += 1;
        }
        let g = self.g;
        let horizon = loop {
            let horizon = self.horizon(&removed);
            let collinear: Vec<usize> = horizon
                .iter()
                .filter(|&&(a, b)| cross(sub(g[b], g[a]), sub(g[i], g[a])) == [0; 3])
                .map(|&(a, b)| self.edges[&(b, a)])
                .collect();
            if collinear.is_empty() {
                break horizon;
            }
            for f in collinear {
                if self.faces[f].alive {
                    self.faces[f].alive = false;
                    removed.push(f);
                }
            }
        };
        let mut orphans = Vec::new();
        for &f in &removed {
            orphans.append(&mut self.conflicts[f]);
            let v = self.faces[f].v;
            for e in 0..3 {
                let key = (v[e], v[(e + 1) % 3]);
                if self.edges.get(&key) == Some(&f) {
                    self.edges.remove(&key);
                }
            }
        }
        orphans.retain(|&q| q != i);
        let first = self.faces.len();
        for (a, b) in horizon {
            self.push([a, b, i]);
        }
        // A point that saw a removed face and is still outside sees one of the new ones.
        let end = self.faces.len();
        self.assign(&orphans, first..end);
    }

    fn finish(self, points: &[Vec3]) -> ConvexHull {
        let faces: Vec<[usize; 3]> = self.faces.iter().filter(|f| f.alive).map(|f| f.v).collect();
        // Vertices in input order, renumbered.
        let mut used = vec![false; points.len()];
        for f in &faces {
            for &v in f {
                used[v] = true;
            }
        }
        let mut index = vec![u32::MAX; points.len()];
        let mut vertices = Vec::new();
        for (i, &u) in used.iter().enumerate() {
            if u {
                index[i] = vertices.len() as u32;
                vertices.push(points[i]);
            }
        }
        let p = |i: usize| points[i].as_dvec3();
        let o = p(faces[0][0]);
        let volume = faces
            .iter()
            .map(|f| {
                let [a, b, c] = f.map(|i| p(i) - o);
                a.dot(b.cross(c))
            })
            .sum::<f64>()
            / 6.0;
        ConvexHull {
            vertices,
            faces: faces.iter().map(|f| f.map(|v| index[v])).collect(),
            volume: volume.max(0.0),
        }
    }
}
