//! Meshes and ray sets for tests and benchmarks, all deterministic (seeded by
//! [`SplitMix64`] where random).

use crate::error::MeshError;
use crate::mesh::{Degenerate, TriMesh};
use glam::{Quat, Vec3};
use impact_narrow::{Aabb, Ray};
use impact_rng::SplitMix64;
use std::f32::consts::TAU;

/// A grid surface `f(u, v)` for `u, v` in `[0, 1]`: `nu × nv` quads, two triangles each.
/// A wrapped direction reuses its first column instead of a seam copy, so a torus comes
/// out closed.
fn grid(
    nu: u32,
    nv: u32,
    wrap_u: bool,
    wrap_v: bool,
    f: impl Fn(f32, f32) -> Vec3,
) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let cols = if wrap_u { nu } else { nu + 1 };
    let rows = if wrap_v { nv } else { nv + 1 };
    let mut vertices = Vec::with_capacity((cols * rows) as usize);
    for j in 0..rows {
        for i in 0..cols {
            vertices.push(f(i as f32 / nu as f32, j as f32 / nv as f32));
        }
    }
    let id = |i: u32, j: u32| (j % rows) * cols + (i % cols);
    let mut triangles = Vec::with_capacity((2 * nu * nv) as usize);
    for j in 0..nv {
        for i in 0..nu {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    (vertices, triangles)
}

/// A closed torus about the z axis: `2 · nu · nv` triangles (`nu` around the axis, `nv`
/// around the tube, both ≥ 3), `0 < minor < major`.
pub fn torus(major: f32, minor: f32, nu: u32, nv: u32) -> Result<TriMesh, MeshError> {
    if nu < 3 || nv < 3 || !(minor > 0.0 && minor < major && major.is_finite()) {
        return Err(MeshError::InvalidParameter(
            "torus needs nu, nv >= 3 and 0 < minor < major",
        ));
    }
    let (v, t) = grid(nu, nv, true, true, |u, v| {
        let (su, cu) = (TAU * u).sin_cos();
        let (sv, cv) = (TAU * v).sin_cos();
        Vec3::new(
            (major + minor * cv) * cu,
            (major + minor * cv) * su,
            minor * sv,
        )
    });
    TriMesh::new(v, t, Degenerate::Reject)
}

/// A closed torus (major radius 1, minor 0.4) with about `triangles` triangles (at least
/// 18), the tube's segment count in proportion to its circumference.
pub fn torus_with_triangles(triangles: u32) -> Result<TriMesh, MeshError> {
    let half = (triangles / 2).max(9) as f32;
    let nv = (half * 0.4).sqrt().round().max(3.0) as u32;
    let nu = ((half / nv as f32).round() as u32).max(3);
    torus(1.0, 0.4, nu, nv)
}

/// A closed UV sphere: `slices` around the axis (≥ 3), `stacks` from pole to pole (≥ 2),
/// one vertex per pole; `2 · slices · (stacks − 1)` triangles.
pub fn uv_sphere(
    center: Vec3,
    radius: f32,
    stacks: u32,
    slices: u32,
) -> Result<TriMesh, MeshError> {
    if stacks < 2 || slices < 3 || !(radius > 0.0 && radius.is_finite()) {
        return Err(MeshError::InvalidParameter(
            "uv_sphere needs stacks >= 2, slices >= 3, radius > 0",
        ));
    }
    let mut vertices = vec![center + Vec3::Z * radius];
    for j in 1..stacks {
        let (st, ct) = (std::f32::consts::PI * j as f32 / stacks as f32).sin_cos();
        for i in 0..slices {
            let (sp, cp) = (TAU * i as f32 / slices as f32).sin_cos();
            vertices.push(center + Vec3::new(st * cp, st * sp, ct) * radius);
        }
    }
    let south = vertices.len() as u32;
    vertices.push(center - Vec3::Z * radius);
    let ring = |j: u32, i: u32| 1 + (j - 1) * slices + i % slices;
    let mut triangles = Vec::new();
    for i in 0..slices {
        triangles.push([0, ring(1, i), ring(1, i + 1)]);
    }
    for j in 1..stacks - 1 {
        for i in 0..slices {
            let (a, b, c, d) = (
                ring(j, i),
                ring(j + 1, i),
                ring(j + 1, i + 1),
                ring(j, i + 1),
            );
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    for i in 0..slices {
        triangles.push([south, ring(stacks - 1, i + 1), ring(stacks - 1, i)]);
    }
    TriMesh::new(vertices, triangles, Degenerate::Reject)
}

/// A heightfield over `[0, size]²` in x and y, `nx × ny` quads (`2 · nx · ny` triangles),
/// heights z from seeded value noise: four octaves of smoothly interpolated lattice
/// values, the coarsest 4 cells across with amplitude `height`, each next one twice as
/// fine and half as high.
pub fn terrain(nx: u32, ny: u32, size: f32, height: f32, seed: u64) -> Result<TriMesh, MeshError> {
    if nx == 0 || ny == 0 || !(size > 0.0 && size.is_finite() && height.is_finite()) {
        return Err(MeshError::InvalidParameter(
            "terrain needs nx, ny >= 1, size > 0, finite height",
        ));
    }
    let mut rng = SplitMix64::new(seed);
    let octaves: Vec<(usize, Vec<f32>)> = (0..4)
        .map(|o| {
            let cells = 4usize << o;
            let lattice = (0..(cells + 1) * (cells + 1))
                .map(|_| rng.next_f32() * 2.0 - 1.0)
                .collect();
            (cells, lattice)
        })
        .collect();
    let noise = |u: f32, v: f32| {
        let mut z = 0.0;
        let mut amplitude = height;
        for (cells, lattice) in &octaves {
            let (x, y) = (u * *cells as f32, v * *cells as f32);
            let (i, j) = ((x as usize).min(cells - 1), (y as usize).min(cells - 1));
            let smooth = |s: f32| s * s * (3.0 - 2.0 * s);
            let (fx, fy) = (smooth(x - i as f32), smooth(y - j as f32));
            let at = |i: usize, j: usize| lattice[j * (cells + 1) + i];
            let bottom = at(i, j) + (at(i + 1, j) - at(i, j)) * fx;
            let top = at(i, j + 1) + (at(i + 1, j + 1) - at(i, j + 1)) * fx;
            z += amplitude * (bottom + (top - bottom) * fy);
            amplitude *= 0.5;
        }
        z
    };
    let (v, t) = grid(nx, ny, false, false, |u, v| {
        Vec3::new(u * size, v * size, noise(u, v))
    });
    TriMesh::new(v, t, Degenerate::Keep)
}

/// `count` independent random triangles: centres uniform in `[−extent, extent]³`, corners
/// within `size` of the centre on each axis.
pub fn soup(count: u32, extent: f32, size: f32, seed: u64) -> Result<TriMesh, MeshError> {
    if count == 0 || !(extent >= 0.0 && size > 0.0 && extent.is_finite() && size.is_finite()) {
        return Err(MeshError::InvalidParameter(
            "soup needs count >= 1, extent >= 0, size > 0",
        ));
    }
    let mut rng = SplitMix64::new(seed);
    let mut uniform = |h: f32| {
        Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * (2.0 * h) - Vec3::splat(h)
    };
    let mut vertices = Vec::with_capacity(3 * count as usize);
    for _ in 0..count {
        let c = uniform(extent);
        for _ in 0..3 {
            vertices.push(c + uniform(size));
        }
    }
    let triangles = (0..count).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect();
    TriMesh::new(vertices, triangles, Degenerate::Keep)
}

/// "Teapot in a stadium": a dense closed torus of about `teapot_triangles` triangles and
/// size 2.8 at the origin, inside a sparse stadium 1000 across (floor, stands and a
/// roof ring: 4096 triangles). The dense part occupies a millionth of the scene's
/// volume, the classic case that defeats uniform subdivision.
pub fn teapot_in_stadium(teapot_triangles: u32) -> Result<TriMesh, MeshError> {
    let teapot = torus_with_triangles(teapot_triangles)?;
    // A bowl of revolution: floor at z = −2, stands rising to the rim at radius 500.
    let (v, t) = grid(64, 32, true, false, |u, v| {
        let (s, c) = (TAU * u).sin_cos();
        let r = 500.0 * v;
        let z = -2.0 + 150.0 * v.powi(4);
        Vec3::new(r * c, r * s, z)
    });
    let stadium = TriMesh::new(v, t, Degenerate::Drop)?;
    teapot.merged(&stadium)
}

/// Camera rays: a `width × height` pinhole image from `eye` towards `target` (vertical
/// field of view `fov_y` radians, z up), row-major, unit directions.
pub fn camera_rays(eye: Vec3, target: Vec3, fov_y: f32, width: u32, height: u32) -> Vec<Ray> {
    let forward = (target - eye).normalize_or_zero();
    let right = forward.cross(Vec3::Z).normalize_or(Vec3::X);
    let up = right.cross(forward);
    let half = (0.5 * fov_y).tan();
    let aspect = width as f32 / height.max(1) as f32;
    let mut rays = Vec::with_capacity((width * height) as usize);
    for j in 0..height {
        for i in 0..width {
            let x = ((i as f32 + 0.5) / width as f32 * 2.0 - 1.0) * half * aspect;
            let y = (1.0 - (j as f32 + 0.5) / height as f32 * 2.0) * half;
            rays.push(Ray::new(eye, (forward + right * x + up * y).normalize()));
        }
    }
    rays
}

/// The box the benchmarks draw random ray origins and points in: the mesh's box grown by
/// 20 % about its centre, so that some start outside the mesh on every side.
pub fn around(mesh: &TriMesh) -> Aabb {
    let b = mesh.aabb();
    Aabb {
        min: b.center() - b.half_extents() * 1.2,
        max: b.center() + b.half_extents() * 1.2,
    }
}

/// `count` incoherent rays: origins uniform in `bounds`, directions uniform on the
/// sphere (unit length).
pub fn random_rays(bounds: &Aabb, count: usize, seed: u64) -> Vec<Ray> {
    let mut rng = SplitMix64::new(seed);
    let size = bounds.max - bounds.min;
    (0..count)
        .map(|_| {
            let u = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32());
            let dir: Quat = rng.next_rotation();
            Ray::new(bounds.min + u * size, dir * Vec3::Z)
        })
        .collect()
}
