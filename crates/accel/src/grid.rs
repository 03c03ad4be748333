//! [`Grid`]: a regular voxel grid over the mesh's box, each triangle listed in every cell
//! it meets (the exact triangle–box test), rays walked cell by cell with the 3D-DDA of
//! Amanatides and Woo (1987, "A Fast Voxel Traversal Algorithm for Ray Tracing") and
//! mailboxed, so a triangle in several cells is tested once per ray.
//!
//! Cells are uniform: a grid is the right structure when triangles are spread evenly
//! and the wrong one when they cluster (the teapot in the stadium puts most of them in
//! one cell).

use crate::bvh::{MeshHit, TraversalStats};
use crate::error::MeshError;
use crate::mesh::TriMesh;
use crate::space::{
    box_interval, lanes, lower, pad_for, partition_queries, triangle_box, triangle_meets_box,
    Partition,
};
use crate::triangle::PreparedRay;
use glam::Vec3;
use impact_narrow::{Aabb, Ray, Volume};

/// Build settings of a [`Grid`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridOptions {
    /// Cells per triangle λ: about `λ·n` cells in all, `(λ·n)^(1/3)` per axis of a cube,
    /// in proportion to the box's sides otherwise.
    pub cells_per_triangle: f32,
    /// Most cells along one axis.
    pub max_resolution: u32,
}

impl Default for GridOptions {
    /// Eight cells per triangle (the fewest instructions per first-hit ray on a torus
    /// and a triangle soup of 10⁴ triangles, of λ = 2, 4, 8, 16), at most 1024 per axis.
    fn default() -> Self {
        GridOptions {
            cells_per_triangle: 8.0,
            max_resolution: 1024,
        }
    }
}

/// The most cells of a grid (cell offsets are 32-bit, and memory is per cell).
const MAX_CELLS: f64 = (1u64 << 25) as f64;

/// A regular grid over a [`TriMesh`].
///
/// ```
/// use impact_accel::{generate, Brute, Grid, GridOptions};
/// use impact_narrow::Ray;
/// use glam::Vec3;
/// let mesh = generate::torus(1.0, 0.4, 32, 16).unwrap();
/// let grid = Grid::build(&mesh, GridOptions::default()).unwrap();
/// let ray = Ray::new(Vec3::new(-3.0, 0.1, 0.05), Vec3::X);
/// assert_eq!(grid.ray_first(&ray, f32::INFINITY), Brute::new(&mesh).ray_first(&ray, f32::INFINITY));
/// ```
#[derive(Clone, Debug)]
pub struct Grid {
    bounds: Aabb,
    cell: Vec3,
    inv_cell: Vec3,
    res: [u32; 3],
    /// Cell `c`'s triangles are `items[start[c]..start[c + 1]]`, ascending.
    start: Vec<u32>,
    items: Vec<u32>,
    tris: Vec<[Vec3; 3]>,
    pad: f32,
    scale: f32,
}

impl Grid {
    /// Builds the grid over `mesh`.
    pub fn build(mesh: &TriMesh, options: GridOptions) -> Result<Grid, MeshError> {
        if !(options.cells_per_triangle > 0.0 && options.cells_per_triangle.is_finite())
            || options.max_resolution == 0
        {
            return Err(MeshError::InvalidParameter(
                "grid needs cells_per_triangle > 0 and max_resolution >= 1",
            ));
        }
        let n = mesh.triangles().len();
        let scale = mesh.scale();
        let pad = pad_for(scale);
        let b = mesh.aabb().expanded(4.0 * pad);
        let size = b.max - b.min;
        // Flat axes (a planar mesh) get one cell; the others share the cell count.
        let largest = size.max_element();
        let flat = size.to_array().map(|s| s < largest * 1e-3);
        let live: Vec<f64> = (0..3)
            .filter(|&a| !flat[a])
            .map(|a| size[a] as f64)
            .collect();
        let target = (options.cells_per_triangle as f64 * n as f64).clamp(1.0, MAX_CELLS);
        let per_unit = (target / live.iter().product::<f64>()).powf(1.0 / live.len() as f64);
        let res = [0, 1, 2].map(|a| {
            if flat[a] {
                1
            } else {
                ((size[a] as f64 * per_unit).round() as u32).clamp(1, options.max_resolution)
            }
        });
        let cell = size / Vec3::new(res[0] as f32, res[1] as f32, res[2] as f32);
        let tris: Vec<[Vec3; 3]> = (0..n).map(|i| mesh.corners(i)).collect();
        let mut grid = Grid {
            bounds: b,
            cell,
            inv_cell: cell.recip(),
            res,
            start: Vec::new(),
            items: Vec::new(),
            tris,
            pad,
            scale,
        };
        // (cell, triangle) pairs, then a counting sort into per-cell lists.
        let mut pairs: Vec<(u32, u32)> = Vec::with_capacity(2 * n);
        for (i, t) in grid.tris.iter().enumerate() {
            let (lo, hi) = grid.cell_range(&triangle_box(t).expanded(pad));
            let single = lo == hi;
            for z in lo[2]..=hi[2] {
                for y in lo[1]..=hi[1] {
                    for x in lo[0]..=hi[0] {
                        let c = [x, y, z];
                        if single || triangle_meets_box(*t, &grid.cell_box(c).expanded(pad)) {
                            pairs.push((grid.cell_index(c) as u32, i as u32));
                        }
                    }
                }
            }
        }
        let cells = res.iter().map(|&r| r as usize).product::<usize>();
        let mut start = vec![0u32; cells + 1];
        for &(c, _) in &pairs {
            start[c as usize + 1] += 1;
        }
        for c in 0..cells {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut items = vec![0u32; pairs.len()];
        for &(c, i) in &pairs {
            items[fill[c as usize] as usize] = i;
            fill[c as usize] += 1;
        }
        grid.start = start;
        grid.items = items;
        Ok(grid)
    }

    /// Cells per axis.
    pub fn resolution(&self) -> [u32; 3] {
        self.res
    }

    /// Bytes held (cell offsets, cell lists, triangle corners).
    pub fn memory_bytes(&self) -> usize {
        self.start.len() * 4
            + self.items.len() * 4
            + self.tris.len() * std::mem::size_of::<[Vec3; 3]>()
            + std::mem::size_of::<Self>()
    }

    /// The box of cell `[x, y, z]`.
    pub fn cell_box(&self, c: [u32; 3]) -> Aabb {
        let at = |k: [u32; 3]| {
            self.bounds.min + Vec3::new(k[0] as f32, k[1] as f32, k[2] as f32) * self.cell
        };
        Aabb {
            min: at(c),
            max: at([c[0] + 1, c[1] + 1, c[2] + 1]),
        }
    }

    /// The triangles listed in cell `[x, y, z]`, ascending.
    pub fn cell_triangles(&self, c: [u32; 3]) -> &[u32] {
        let i = self.cell_index(c);
        &self.items[self.start[i] as usize..self.start[i + 1] as usize]
    }

    fn cell_index(&self, c: [u32; 3]) -> usize {
        (c[0] as usize)
            + self.res[0] as usize * (c[1] as usize + self.res[1] as usize * c[2] as usize)
    }

    /// The cell holding `p`, clamped into the grid.
    #[inline(always)]
    fn cell_of(&self, p: Vec3) -> [u32; 3] {
        let f = (p - self.bounds.min) * self.inv_cell;
        [0, 1, 2].map(|a| (f[a].max(0.0) as u32).min(self.res[a] - 1))
    }

    /// The range of cells a box touches, clamped into the grid.
    fn cell_range(&self, b: &Aabb) -> ([u32; 3], [u32; 3]) {
        (self.cell_of(b.min), self.cell_of(b.max))
    }

    /// Whether `p` is inside the closed mesh (ray parity; the surface counts as inside).
    pub fn contains_point(&self, p: Vec3) -> bool {
        crate::space::contains_point(self, p)
    }
}

partition_queries!(Grid);

impl Partition for Grid {
    fn corners(&self) -> &[[Vec3; 3]] {
        &self.tris
    }
    fn scale(&self) -> f32 {
        self.scale
    }

    fn ray_regions(
        &self,
        pr: &PreparedRay,
        max_t: f32,
        stats: &mut TraversalStats,
        mut visit: impl FnMut(&[u32]) -> f32,
    ) {
        let Some((t0, t1)) = box_interval(pr, &self.bounds, max_t) else {
            return;
        };
        let (o, d) = (pr.ray.origin, pr.ray.dir);
        let mut c = self.cell_of(o + d * t0);
        let mut index = self.cell_index(c);
        let stride = [
            1isize,
            self.res[0] as isize,
            (self.res[0] * self.res[1]) as isize,
        ];
        let up = [d.x > 0.0, d.y > 0.0, d.z > 0.0, false];
        let (o, inv) = (lanes(o), lanes(pr.inv_dir));
        let (lo, size) = (lanes(self.bounds.min), lanes(self.cell));
        // Each plane is computed afresh from its cell index, not summed up, so the error
        // does not grow along the ray; only the axis stepped across changes its plane.
        let plane_t = |a: usize, c: u32| {
            let a = a & 3;
            let k = c + up[a] as u32;
            (lo[a] + k as f32 * size[a] - o[a]) * inv[a]
        };
        let mut next = [f32::INFINITY; 3];
        for a in 0..3 {
            if d[a] != 0.0 {
                next[a] = plane_t(a, c[a]);
            }
        }
        let mut cells = 0u64;
        loop {
            cells += 1;
            let bound =
                visit(&self.items[self.start[index] as usize..self.start[index + 1] as usize]);
            // The cell boundary met first (ties to the lower axis).
            let axis = if next[0] <= next[1] && next[0] <= next[2] {
                0
            } else if next[1] <= next[2] {
                1
            } else {
                2
            };
            let exit = next[axis];
            if exit >= t1 || lower(exit) > bound {
                break;
            }
            if up[axis] {
                if c[axis] + 1 >= self.res[axis] {
                    break;
                }
                c[axis] += 1;
                index = (index as isize + stride[axis]) as usize;
            } else {
                if c[axis] == 0 {
                    break;
                }
                c[axis] -= 1;
                index = (index as isize - stride[axis]) as usize;
            }
            next[axis] = plane_t(axis, c[axis]);
        }
        stats.nodes += cells;
    }

    fn box_regions(&self, b: &Aabb, mut visit: impl FnMut(&[u32])) {
        let b = b.expanded(self.pad);
        if !crate::space::boxes_meet(&b, &self.bounds) {
            return;
        }
        let (lo, hi) = self.cell_range(&b);
        for z in lo[2]..=hi[2] {
            for y in lo[1]..=hi[1] {
                for x in lo[0]..=hi[0] {
                    visit(self.cell_triangles([x, y, z]));
                }
            }
        }
    }
}
