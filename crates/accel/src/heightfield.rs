//! The heightfield: a regular grid of heights, y up, answering contacts from the cells
//! a query overlaps with triangles made on the fly (none stored).
//!
//! Sample `(row, column)` sits at local `(column · cell, height, row · cell)`: rows run
//! along z, columns along x, the grid's corner at the origin. Cell `(r, c)` is split
//! along the diagonal from `(c, r + 1)` to `(c + 1, r)` into triangle 0 =
//! `[p00, p10, p01]` and triangle 1 = `[p10, p11, p01]` (`pij` is the sample at row
//! `r + i`, column `c + j`), both wound with +y up: parry3d's default split. Triangle ids are
//! `2 · (r · (columns − 1) + c) + half`.

use crate::generate;
use glam::Vec3;
use impact_narrow::Aabb;
use std::ops::Range;
use thiserror::Error;

/// Why a heightfield could not be built, parsed or loaded.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum HeightFieldError {
    /// Fewer than 2 rows or 2 columns of samples (no cell).
    #[error("a heightfield needs at least 2 × 2 samples, got {rows} × {columns}")]
    TooSmall {
        /// Rows given.
        rows: usize,
        /// Columns given.
        columns: usize,
    },
    /// The grid is larger than triangle ids in 32 bits allow.
    #[error("a heightfield of {rows} × {columns} samples has too many cells")]
    TooLarge {
        /// Rows given.
        rows: usize,
        /// Columns given.
        columns: usize,
    },
    /// The height list does not have `rows × columns` entries.
    #[error("expected {expected} heights (rows × columns), got {got}")]
    WrongCount {
        /// `rows × columns`.
        expected: usize,
        /// Heights given.
        got: usize,
    },
    /// A height is NaN or infinite.
    #[error("height {index} is not finite")]
    NonFiniteHeight {
        /// Index in row-major order.
        index: usize,
    },
    /// The cell size is not positive and finite.
    #[error("the cell size must be positive and finite, got {0}")]
    BadCellSize(f32),
    /// The text is not a heightfield file.
    #[error("line {line}: {message}")]
    Parse {
        /// 1-based line.
        line: usize,
        /// What was wrong.
        message: String,
    },
    /// The file could not be read.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// The system's message.
        message: String,
    },
}

/// A validated grid of heights; see the [module](self) for the layout.
///
/// ```
/// use impact_accel::HeightField;
/// let hf = HeightField::new(2, 3, 0.5, vec![0.0, 0.1, 0.2, 0.0, 0.1, 0.2]).unwrap();
/// assert_eq!(hf.triangle_count(), 4);
/// assert!((hf.height_at(0.5, 0.25).unwrap() - 0.1).abs() < 1e-6);
/// assert!(HeightField::new(1, 3, 0.5, vec![0.0; 3]).is_err());
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct HeightField {
    rows: usize,
    columns: usize,
    cell: f32,
    heights: Vec<f32>,
    min_height: f32,
    max_height: f32,
}

impl HeightField {
    /// A heightfield of `rows × columns` samples (both ≥ 2) in row-major order, `cell`
    /// metres apart on x and z.
    pub fn new(
        rows: usize,
        columns: usize,
        cell: f32,
        heights: Vec<f32>,
    ) -> Result<HeightField, HeightFieldError> {
        if rows < 2 || columns < 2 {
            return Err(HeightFieldError::TooSmall { rows, columns });
        }
        let cells = (rows - 1).checked_mul(columns - 1);
        if cells.is_none_or(|c| c > (u32::MAX / 2) as usize) {
            return Err(HeightFieldError::TooLarge { rows, columns });
        }
        if heights.len() != rows * columns {
            return Err(HeightFieldError::WrongCount {
                expected: rows * columns,
                got: heights.len(),
            });
        }
        if !(cell > 0.0 && cell.is_finite()) {
            return Err(HeightFieldError::BadCellSize(cell));
        }
        if let Some(index) = heights.iter().position(|h| !h.is_finite()) {
            return Err(HeightFieldError::NonFiniteHeight { index });
        }
        let min_height = heights.iter().copied().fold(f32::INFINITY, f32::min);
        let max_height = heights.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        Ok(HeightField {
            rows,
            columns,
            cell,
            heights,
            min_height,
            max_height,
        })
    }

    /// Seeded terrain of `rows × columns` samples: the heights of
    /// [`generate::terrain`] (value noise of amplitude `amplitude`) over the grid.
    pub fn generate(
        rows: usize,
        columns: usize,
        cell: f32,
        amplitude: f32,
        seed: u64,
    ) -> Result<HeightField, HeightFieldError> {
        if rows < 2 || columns < 2 {
            return Err(HeightFieldError::TooSmall { rows, columns });
        }
        if rows > u32::MAX as usize || columns > u32::MAX as usize {
            return Err(HeightFieldError::TooLarge { rows, columns });
        }
        if !(cell > 0.0 && cell.is_finite()) {
            return Err(HeightFieldError::BadCellSize(cell));
        }
        let mesh = generate::terrain(columns as u32 - 1, rows as u32 - 1, 1.0, amplitude, seed)
            .map_err(|_| HeightFieldError::NonFiniteHeight { index: 0 })?;
        // The generator's grid is row-major over (x, y) with z up: its z is our height.
        let heights = mesh.vertices().iter().map(|v| v.z).collect();
        HeightField::new(rows, columns, cell, heights)
    }

    /// Parses the `impact-hfield/1` text format (docs/formats-mesh.md): a header line
    /// `impact-hfield/1 ROWS COLUMNS CELL`, then `ROWS` lines of `COLUMNS` heights.
    /// Lines starting with `#` and blank lines are skipped.
    ///
    /// ```
    /// use impact_accel::HeightField;
    /// let hf = HeightField::parse("impact-hfield/1 2 2 1.0\n0 0\n0 1\n").unwrap();
    /// assert_eq!((hf.rows(), hf.columns()), (2, 2));
    /// assert!(HeightField::parse("impact-hfield/1 2 2 1.0\n0 0\n").is_err());
    /// ```
    pub fn parse(text: &str) -> Result<HeightField, HeightFieldError> {
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let bad = |line: usize, message: &str| HeightFieldError::Parse {
            line,
            message: message.to_string(),
        };
        let (line, header) = lines.next().ok_or_else(|| bad(1, "empty file"))?;
        let fields: Vec<&str> = header.split_whitespace().collect();
        let [tag, rows, columns, cell] = fields[..] else {
            return Err(bad(line, "expected `impact-hfield/1 ROWS COLUMNS CELL`"));
        };
        if tag != "impact-hfield/1" {
            return Err(bad(line, "not an impact-hfield/1 file"));
        }
        let rows: usize = rows.parse().map_err(|_| bad(line, "bad row count"))?;
        let columns: usize = columns.parse().map_err(|_| bad(line, "bad column count"))?;
        let cell: f32 = cell.parse().map_err(|_| bad(line, "bad cell size"))?;
        let mut heights = Vec::with_capacity(rows.saturating_mul(columns).min(1 << 24));
        let mut last = line;
        for (line, text) in lines {
            last = line;
            let before = heights.len();
            for value in text.split_whitespace() {
                heights.push(value.parse().map_err(|_| bad(line, "bad height"))?);
            }
            if heights.len() - before != columns {
                return Err(bad(line, "a row must have COLUMNS heights"));
            }
        }
        if heights.len() != rows.saturating_mul(columns) {
            return Err(bad(last, "expected ROWS rows of heights"));
        }
        HeightField::new(rows, columns, cell, heights)
    }

    /// Reads and [parses](Self::parse) a file.
    pub fn load(path: &std::path::Path) -> Result<HeightField, HeightFieldError> {
        let text = std::fs::read_to_string(path).map_err(|e| HeightFieldError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        HeightField::parse(&text)
    }

    /// Sample rows (along z).
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Sample columns (along x).
    pub fn columns(&self) -> usize {
        self.columns
    }

    /// Distance between samples on x and z.
    pub fn cell_size(&self) -> f32 {
        self.cell
    }

    /// The heights, row-major.
    pub fn heights(&self) -> &[f32] {
        &self.heights
    }

    /// The sample at `(row, column)`, local coordinates.
    #[inline]
    pub fn sample(&self, row: usize, column: usize) -> Vec3 {
        Vec3::new(
            column as f32 * self.cell,
            self.heights[row * self.columns + column],
            row as f32 * self.cell,
        )
    }

    /// The local bounding box.
    pub fn aabb(&self) -> Aabb {
        Aabb {
            min: Vec3::new(0.0, self.min_height, 0.0),
            max: Vec3::new(
                (self.columns - 1) as f32 * self.cell,
                self.max_height,
                (self.rows - 1) as f32 * self.cell,
            ),
        }
    }

    /// Number of triangles, two per cell.
    pub fn triangle_count(&self) -> usize {
        2 * (self.rows - 1) * (self.columns - 1)
    }

    /// The corners of triangle `id` (see the [module](self)), or `None` out of range.
    #[inline]
    pub fn triangle(&self, id: u32) -> Option<[Vec3; 3]> {
        let id = id as usize;
        if id >= self.triangle_count() {
            return None;
        }
        let cell = id / 2;
        let (r, c) = (cell / (self.columns - 1), cell % (self.columns - 1));
        let (p00, p10, p01) = (
            self.sample(r, c),
            self.sample(r + 1, c),
            self.sample(r, c + 1),
        );
        Some(if id & 1 == 0 {
            [p00, p10, p01]
        } else {
            [p10, self.sample(r + 1, c + 1), p01]
        })
    }

    /// The ids of the neighbours across each edge of triangle `id` (edge `k` from corner
    /// `k` to `k + 1`), `None` on the border.
    pub fn neighbours(&self, id: u32) -> [Option<u32>; 3] {
        let w = self.columns - 1;
        let id = id as usize;
        let cell = id / 2;
        let (r, c) = (cell / w, cell % w);
        let at = |r: usize, c: usize, half: usize| Some((2 * (r * w + c) + half) as u32);
        if id & 1 == 0 {
            [
                if c > 0 { at(r, c - 1, 1) } else { None },
                at(r, c, 1),
                if r > 0 { at(r - 1, c, 1) } else { None },
            ]
        } else {
            [
                if r + 2 < self.rows {
                    at(r + 1, c, 0)
                } else {
                    None
                },
                if c + 2 < self.columns {
                    at(r, c + 1, 0)
                } else {
                    None
                },
                at(r, c, 0),
            ]
        }
    }

    /// The height of the surface at local `(x, z)`, `None` outside the grid.
    pub fn height_at(&self, x: f32, z: f32) -> Option<f32> {
        let (cols, rows) = self.cell_ranges(x, x, z, z)?;
        let (c, r) = (cols.start, rows.start);
        let (u, v) = (x / self.cell - c as f32, z / self.cell - r as f32);
        let (h00, h10, h01, h11) = (
            self.sample(r, c).y,
            self.sample(r + 1, c).y,
            self.sample(r, c + 1).y,
            self.sample(r + 1, c + 1).y,
        );
        // Below the diagonal u + v = 1 lies triangle 0.
        Some(if u + v <= 1.0 {
            h00 + (h01 - h00) * u + (h10 - h00) * v
        } else {
            h11 + (h10 - h11) * (1.0 - u) + (h01 - h11) * (1.0 - v)
        })
    }

    /// The cells (columns, rows) whose x–z footprint meets `[x0, x1] × [z0, z1]`, or
    /// `None` when none does.
    pub fn cell_ranges(
        &self,
        x0: f32,
        x1: f32,
        z0: f32,
        z1: f32,
    ) -> Option<(Range<usize>, Range<usize>)> {
        let span = |lo: f32, hi: f32, n: usize| -> Option<Range<usize>> {
            let (lo, hi) = (lo / self.cell, hi / self.cell);
            if !(hi >= 0.0 && lo <= n as f32) {
                return None;
            }
            let a = (lo.max(0.0) as usize).min(n - 1);
            let b = (hi.max(0.0) as usize).min(n - 1);
            Some(a..b + 1)
        };
        Some((
            span(x0, x1, self.columns - 1)?,
            span(z0, z1, self.rows - 1)?,
        ))
    }

    /// The samples of cell `(row, column)`: `[p00, p10, p01, p11]` (`pij` at row
    /// `row + i`, column `column + j`), its triangles `[p00, p10, p01]` and
    /// `[p10, p11, p01]`.
    #[inline]
    pub(crate) fn cell_corners(&self, row: usize, column: usize) -> [Vec3; 4] {
        [
            self.sample(row, column),
            self.sample(row + 1, column),
            self.sample(row, column + 1),
            self.sample(row + 1, column + 1),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn neighbours_share_an_edge_with_reversed_corners() {
        let hf = HeightField::generate(5, 6, 0.5, 1.0, 3).unwrap();
        for id in 0..hf.triangle_count() as u32 {
            let t = hf.triangle(id).unwrap();
            for (k, n) in hf.neighbours(id).into_iter().enumerate() {
                let Some(n) = n else {
                    continue;
                };
                let u = hf.triangle(n).unwrap();
                let (a, b) = (t[k], t[(k + 1) % 3]);
                let shared = (0..3).any(|j| u[j] == b && u[(j + 1) % 3] == a);
                assert!(shared, "triangle {id} edge {k} and neighbour {n}");
            }
        }
    }

    #[test]
    fn height_at_matches_the_triangles() {
        let hf = HeightField::generate(4, 4, 1.0, 2.0, 9).unwrap();
        for id in 0..hf.triangle_count() as u32 {
            let [a, b, c] = hf.triangle(id).unwrap();
            let p = (a + b + c) / 3.0;
            let h = hf.height_at(p.x, p.z).unwrap();
            assert!((h - p.y).abs() < 1e-5, "{id}: {h} vs {}", p.y);
        }
        assert!(hf.height_at(-0.1, 1.0).is_none());
    }

    #[test]
    fn invalid_heightfields_are_typed_errors() {
        assert_eq!(
            HeightField::new(2, 2, 1.0, vec![0.0, f32::NAN, 0.0, 0.0]),
            Err(HeightFieldError::NonFiniteHeight { index: 1 })
        );
        assert!(matches!(
            HeightField::new(2, 2, 0.0, vec![0.0; 4]),
            Err(HeightFieldError::BadCellSize(_))
        ));
        assert!(matches!(
            HeightField::new(2, 2, 1.0, vec![0.0; 3]),
            Err(HeightFieldError::WrongCount { .. })
        ));
        assert!(matches!(
            HeightField::parse("impact-hfield/1 2 2 1\n0 0 0\n0 0\n"),
            Err(HeightFieldError::Parse { line: 2, .. })
        ));
    }
}
