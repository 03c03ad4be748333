//! Wavefront OBJ loading through `tobj`.

use crate::error::MeshError;
use crate::mesh::{Degenerate, TriMesh};
use glam::Vec3;
use std::path::Path;

/// Which objects of an OBJ file make the mesh.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ObjObjects {
    /// Only the first object (or group).
    First,
    /// All objects merged in file order, so triangle indices follow the file's face order.
    Merged,
}

/// Loads an OBJ file: polygons fan-triangulated in face order, positions only (normals,
/// texture coordinates, materials, points and lines ignored). Errors name the file and,
/// where a line is at fault, the line.
pub fn load_obj(
    path: impl AsRef<Path>,
    objects: ObjObjects,
    policy: Degenerate,
) -> Result<TriMesh, MeshError> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|e| MeshError::Obj {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    parse_obj(&text, objects, policy).map_err(|e| match e {
        MeshError::Obj { message, .. } => MeshError::Obj {
            path: path.display().to_string(),
            message,
        },
        other => other,
    })
}

/// [`load_obj`] on the text of a file (errors carry the path `"<obj>"`).
pub fn parse_obj(
    text: &str,
    objects: ObjObjects,
    policy: Degenerate,
) -> Result<TriMesh, MeshError> {
    let options = tobj::LoadOptions {
        single_index: false,
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let mut reader = std::io::BufReader::new(text.as_bytes());
    let loaded = tobj::load_obj_buf(&mut reader, &options, |_| {
        Err(tobj::LoadError::GenericFailure)
    });
    let models = match loaded {
        Ok((models, _materials)) => models,
        Err(e) => {
            return Err(MeshError::Obj {
                path: "<obj>".into(),
                message: match first_bad_line(text) {
                    Some((line, why)) => format!("line {line}: {why}"),
                    None => format!("{e}"),
                },
            })
        }
    };
    let take = match objects {
        ObjObjects::First => models.len().min(1),
        ObjObjects::Merged => models.len(),
    };
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for m in &models[..take] {
        let base = vertices.len() as u32;
        vertices.extend(
            m.mesh
                .positions
                .chunks_exact(3)
                .map(|p| Vec3::new(p[0], p[1], p[2])),
        );
        triangles.extend(
            m.mesh
                .indices
                .chunks_exact(3)
                .map(|t| [t[0] + base, t[1] + base, t[2] + base]),
        );
    }
    TriMesh::new(vertices, triangles, policy)
}

/// The first line tobj would reject, found again by hand because tobj's errors carry no
/// position: a vertex without three numbers, or a face whose corner is not a valid index.
fn first_bad_line(text: &str) -> Option<(usize, String)> {
    let mut vertex_count = 0i64;
    for (n, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => {
                let coords: Vec<&str> = words.collect();
                if coords.len() < 3 || coords[..3].iter().any(|c| c.parse::<f32>().is_err()) {
                    return Some((
                        n + 1,
                        format!("vertex needs three numbers: `{}`", line.trim()),
                    ));
                }
                vertex_count += 1;
            }
            Some("f") => {
                let corners: Vec<&str> = words.collect();
                if corners.len() < 3 {
                    return Some((
                        n + 1,
                        format!("face needs three corners: `{}`", line.trim()),
                    ));
                }
                for c in corners {
                    let index = c.split('/').next().unwrap_or("");
                    let ok = match index.parse::<i64>() {
                        Ok(i) if i > 0 => i <= vertex_count,
                        Ok(i) if i < 0 => -i <= vertex_count,
                        _ => false,
                    };
                    if !ok {
                        return Some((n + 1, format!("face corner `{c}` is not a vertex index")));
                    }
                }
            }
            _ => {}
        }
    }
    None
}
