//! Mesh files: STL (binary or ASCII, via stl_io) and OBJ (via tobj), in metres. Used for
//! part shapes and robot collision geometry.

use crate::geom::Pt3;
use crate::geom::shape::Mesh;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Every mesh file this process has tried to read, so that the command line can refuse to
/// write an output over one (meshes are not text sources, so `diag::SourceMap` does not list
/// them).
static READ: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// The mesh files read so far (see [`read_mesh`]).
pub fn files_read() -> Vec<PathBuf> {
    READ.lock().map(|r| r.clone()).unwrap_or_default()
}

/// Reads a mesh file, choosing the format by extension. The error says why in words a user
/// can act on.
pub fn read_mesh(path: &Path) -> Result<Mesh, String> {
    if let Ok(mut read) = READ.lock()
        && !read.iter().any(|p| p == path)
    {
        read.push(path.to_path_buf());
    }
    let extension = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let read = || crate::diag::read_input(path).map_err(|e| format!("cannot read it: {}", crate::diag::io_reason(&e)));
    let mesh = match extension.as_deref() {
        Some("stl") => read_stl(&read()?)?,
        Some("obj") => read_obj(&read()?)?,
        Some(other) => {
            return Err(format!("`.{other}` files are not supported; use STL or OBJ"));
        }
        None => return Err("the file has no extension; use a `.stl` or `.obj` file".into()),
    };
    validate(mesh)
}

fn read_stl(bytes: &[u8]) -> Result<Mesh, String> {
    let mut cursor = std::io::Cursor::new(bytes);
    let stl = stl_io::read_stl(&mut cursor).map_err(|e| match e.kind() {
        std::io::ErrorKind::UnexpectedEof => "it is not a valid STL file: it ends before its last triangle".to_string(),
        _ => format!("it is not a valid STL file: {e}"),
    })?;
    let vertices = stl.vertices.iter().map(|v| Pt3::new(f64::from(v[0]), f64::from(v[1]), f64::from(v[2]))).collect();
    let triangles = stl.faces.iter().map(|f| f.vertices.map(|i| u32::try_from(i).unwrap_or(u32::MAX))).collect();
    Ok(Mesh { vertices, triangles })
}

fn read_obj(bytes: &[u8]) -> Result<Mesh, String> {
    let mut reader = std::io::BufReader::new(bytes);
    let options = tobj::LoadOptions { triangulate: true, single_index: true, ..Default::default() };
    let (models, _) = tobj::load_obj_buf(&mut reader, &options, |_| Err(tobj::LoadError::OpenFileFailed))
        .map_err(|e| format!("it is not a valid OBJ file: {e}"))?;
    let mut mesh = Mesh { vertices: Vec::new(), triangles: Vec::new() };
    for model in models {
        let base = u32::try_from(mesh.vertices.len()).map_err(|_| "it has too many vertices".to_string())?;
        let positions = &model.mesh.positions;
        mesh.vertices
            .extend(positions.chunks_exact(3).map(|p| Pt3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]))));
        mesh.triangles.extend(model.mesh.indices.chunks_exact(3).map(|t| [t[0] + base, t[1] + base, t[2] + base]));
    }
    Ok(mesh)
}

fn validate(mesh: Mesh) -> Result<Mesh, String> {
    if mesh.triangles.is_empty() {
        return Err("it has no triangles".into());
    }
    if mesh.vertices.iter().any(|v| !v.coords.iter().all(|c| c.is_finite())) {
        return Err("it has a vertex with a NaN or infinite coordinate".into());
    }
    let count = mesh.vertices.len();
    if mesh.triangles.iter().flatten().any(|&i| i as usize >= count) {
        return Err("a triangle refers to a vertex that does not exist".into());
    }
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_ascii_stl_and_obj() {
        let stl = b"solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
        let mesh = validate(read_stl(stl).unwrap()).unwrap();
        assert_eq!((mesh.vertices.len(), mesh.triangles.len()), (3, 1));
        let obj = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
        let mesh = validate(read_obj(obj).unwrap()).unwrap();
        assert_eq!((mesh.vertices.len(), mesh.triangles.len()), (4, 2));
    }

    #[test]
    fn rejects_garbage() {
        assert!(read_stl(b"not an stl").is_err());
        let mut truncated = vec![0u8; 80];
        truncated.extend_from_slice(&1000u32.to_le_bytes());
        assert!(read_stl(&truncated).is_err());
        assert!(validate(read_obj(b"v 0 0 0\n").unwrap()).is_err());
        assert!(
            validate(
                read_obj(b"v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
                    .unwrap_or(Mesh { vertices: vec![], triangles: vec![] })
            )
            .is_err()
        );
    }
}
