//! Point sets for the fitting and ray tests: cube corners, dense face grids, and the
//! bundled `fixtures/shapes/` files.

use glam::Vec3;

/// The 8 corners of the unit cube `[0, 1]³`, bit `i` of the index choosing 1 on axis `i`.
pub fn cube_corners() -> Vec<Vec3> {
    (0..8)
        .map(|i| Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32))
        .collect()
}

/// An `(n + 1)²` grid on each of the six faces of the unit cube (edges and corners
/// repeated): many coplanar and collinear points.
pub fn cube_face_grid(n: usize) -> Vec<Vec3> {
    let mut grid = Vec::new();
    for i in 0..=n {
        for j in 0..=n {
            let (u, v) = (i as f32 / n as f32, j as f32 / n as f32);
            for f in [0.0, 1.0] {
                grid.extend([Vec3::new(f, u, v), Vec3::new(u, f, v), Vec3::new(u, v, f)]);
            }
        }
    }
    grid
}

/// The bundled point-set fixtures (`fixtures/shapes/`, compiled in), by file name.
pub fn fixtures() -> Vec<(&'static str, Vec<Vec3>)> {
    macro_rules! fixture {
        ($name:literal) => {
            (
                $name,
                impact_narrow::fit::parse_points(include_str!(concat!(
                    env!("CARGO_MANIFEST_DIR"),
                    "/../../fixtures/shapes/",
                    $name
                )))
                .expect($name),
            )
        };
    }
    vec![
        fixture!("blob.xyz"),
        fixture!("ellipsoid.xyz"),
        fixture!("l_block.xyz"),
        fixture!("plank.xyz"),
        fixture!("torus.xyz"),
    ]
}
