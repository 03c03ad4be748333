//! Expansion of generators into bodies.

use super::{BodyDesc, BodyKind, Generator, GeneratorError, MassDesc, ShapeDesc, Template};
use glam::{Quat, Vec3};

/// Hard cap on what one generator may produce, so a typo (a count of 10^9) is an error
/// rather than an out-of-memory abort.
const MAX_GENERATED: u64 = 10_000_000;

pub(super) fn kind_name(g: &Generator) -> &'static str {
    match g {
        Generator::Grid { .. } => "Grid",
        Generator::Rain { .. } => "Rain",
        Generator::Pyramid { .. } => "Pyramid",
        Generator::Column { .. } => "Column",
        Generator::Heap { .. } => "Heap",
    }
}

fn body_at(t: &Template, position: Vec3, rotation: Quat) -> BodyDesc {
    BodyDesc {
        name: None,
        shape: t.shape.clone(),
        position,
        rotation,
        velocity: t.velocity,
        angular_velocity: Vec3::ZERO,
        kind: t.kind,
        mass: t.mass,
        bullet: false,
    }
}

fn check_count(count: u64) -> Result<usize, GeneratorError> {
    if count > MAX_GENERATED {
        Err(GeneratorError::TooMany {
            count,
            max: MAX_GENERATED,
        })
    } else {
        Ok(count as usize)
    }
}

fn check_gap(gap: f32) -> Result<(), GeneratorError> {
    if gap.is_finite() && gap >= 0.0 {
        Ok(())
    } else {
        Err(GeneratorError::Gap { value: gap })
    }
}

pub(super) fn expand(g: &Generator, out: &mut Vec<BodyDesc>) -> Result<(), GeneratorError> {
    match g {
        Generator::Grid {
            body,
            origin,
            counts,
            spacing,
        } => {
            let n = check_count(counts.iter().map(|&c| c as u64).product())?;
            if !(origin.is_finite() && spacing.is_finite()) {
                return Err(GeneratorError::Grid {
                    origin: *origin,
                    spacing: *spacing,
                });
            }
            out.reserve(n);
            for y in 0..counts[1] {
                for z in 0..counts[2] {
                    for x in 0..counts[0] {
                        let p = *origin + Vec3::new(x as f32, y as f32, z as f32) * *spacing;
                        out.push(body_at(body, p, body.rotation));
                    }
                }
            }
        }
        Generator::Rain {
            body,
            count,
            min,
            max,
            seed,
            random_rotation,
        } => {
            let n = check_count(*count as u64)?;
            if !(min.is_finite() && max.is_finite() && min.cmple(*max).all()) {
                return Err(GeneratorError::RainBox {
                    min: *min,
                    max: *max,
                });
            }
            let mut rng = impact_rng::SplitMix64::new(*seed);
            out.reserve(n);
            for _ in 0..n {
                let t = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32());
                let p = *min + (*max - *min) * t;
                let q = if *random_rotation {
                    rng.next_rotation()
                } else {
                    body.rotation
                };
                out.push(body_at(body, p, q));
            }
        }
        Generator::Pyramid {
            body,
            base,
            origin,
            gap,
        } => {
            check_gap(*gap)?;
            let b = *base as u64;
            let n = check_count(b * (b + 1) / 2)?;
            let cell = body.shape.local_half_extents() * 2.0 + Vec3::splat(*gap);
            out.reserve(n);
            for row in 0..*base {
                let count = base - row;
                // Row `row` is centred on the pyramid's axis: its first body sits half a
                // cell in from the left end of the row below.
                let left = -(count as f32 - 1.0) * 0.5 * cell.x;
                let y = (row as f32 + 0.5) * cell.y;
                for i in 0..count {
                    let p = *origin + Vec3::new(left + i as f32 * cell.x, y, 0.0);
                    out.push(body_at(body, p, body.rotation));
                }
            }
        }
        Generator::Column {
            body,
            count,
            origin,
            gap,
        } => {
            check_gap(*gap)?;
            let n = check_count(*count as u64)?;
            let h = body.shape.local_half_extents().y;
            out.reserve(n);
            for i in 0..n {
                let y = h + i as f32 * (2.0 * h + gap);
                out.push(body_at(
                    body,
                    *origin + Vec3::new(0.0, y, 0.0),
                    body.rotation,
                ));
            }
        }
        Generator::Heap {
            count,
            origin,
            columns,
            size,
            density,
            seed,
        } => heap(*count, *origin, *columns, *size, *density, *seed, out)?,
    }
    Ok(())
}

fn check_range(what: &'static str, (min, max): (f32, f32)) -> Result<(), GeneratorError> {
    if min.is_finite() && max.is_finite() && 0.0 < min && min <= max {
        Ok(())
    } else {
        Err(GeneratorError::HeapRange { what, min, max })
    }
}

fn heap(
    count: u32,
    origin: Vec3,
    columns: [u32; 2],
    size: (f32, f32),
    density: (f32, f32),
    seed: u64,
    out: &mut Vec<BodyDesc>,
) -> Result<(), GeneratorError> {
    let n = check_count(count as u64)?;
    check_range("size", size)?;
    check_range("density", density)?;
    if !origin.is_finite() {
        return Err(GeneratorError::HeapOrigin { origin });
    }
    if columns.contains(&0) {
        return Err(GeneratorError::HeapColumns { columns });
    }
    // The bounding sphere of the largest box (a cube of edge `size.1`) fits a cell in
    // any orientation.
    let cell = size.1 * 3f32.sqrt();
    let [nx, nz] = columns.map(|c| c as usize);
    let corner = origin - Vec3::new(nx as f32 - 1.0, 0.0, nz as f32 - 1.0) * (0.5 * cell);
    let mut rng = impact_rng::SplitMix64::new(seed);
    out.reserve(n);
    for i in 0..n {
        let (x, z, y) = (i % nx, (i / nx) % nz, i / (nx * nz));
        let s = size.0 + (size.1 - size.0) * rng.next_f32();
        let shape = match rng.below(3) {
            0 => ShapeDesc::Sphere { radius: 0.5 * s },
            1 => ShapeDesc::Capsule {
                half_height: 0.25 * s,
                radius: 0.25 * s,
            },
            _ => {
                let mut aspect = || 0.5 + 0.5 * rng.next_f32();
                ShapeDesc::Box {
                    half_extents: 0.5 * s * Vec3::new(1.0, aspect(), aspect()),
                }
            }
        };
        let rho = density.0 + (density.1 - density.0) * rng.next_f32();
        let position = corner + Vec3::new(x as f32, y as f32 + 0.5, z as f32) * cell;
        out.push(BodyDesc {
            name: None,
            shape,
            position,
            rotation: rng.next_rotation(),
            velocity: Vec3::ZERO,
            angular_velocity: Vec3::ZERO,
            kind: BodyKind::Dynamic,
            mass: MassDesc::Density(rho),
            bullet: false,
        });
    }
    Ok(())
}
