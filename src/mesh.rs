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

/// The largest mesh file read, in bytes: 512 MiB, an OBJ of some six million triangles. A
/// bigger file is refused before it is read, so that a mistaken path to a scan of a building
/// fails at once instead of filling the memory.
pub const MAX_MESH_BYTES: u64 = 512 << 20;
/// The most triangles a mesh may have: five million, ten times a detailed scanned object.
/// Binary STL files say their count in their header and are refused before they are parsed.
pub const MAX_TRIANGLES: usize = 5_000_000;

/// Why a mesh file does not load, in words a user can act on (the caller names the file).
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    #[error("cannot read it: {}", crate::diag::io_reason(.0))]
    Read(#[source] std::io::Error),
    #[error("`.{extension}` files are not supported; use STL or OBJ")]
    Unsupported { extension: String },
    #[error("the file has no extension; use a `.stl` or `.obj` file")]
    NoExtension,
    #[error("it is not a valid STL file: it ends before its last triangle")]
    StlTruncated,
    #[error("it is not a valid STL file: {0}")]
    Stl(#[source] std::io::Error),
    #[error("it is not a valid OBJ file: {0}")]
    Obj(#[source] tobj::LoadError),
    #[error("it has too many vertices")]
    TooManyVertices,
    #[error("it is {} MiB, more than the {} MiB a mesh may be (simplify it, e.g. with a quadric decimation)", .0 >> 20, MAX_MESH_BYTES >> 20)]
    TooLarge(u64),
    #[error(
        "it has {0} triangles, more than the {MAX_TRIANGLES} a mesh may have (simplify it, e.g. with a quadric decimation)"
    )]
    TooManyTriangles(usize),
    #[error("it has no triangles")]
    NoTriangles,
    #[error("it has a vertex with a NaN or infinite coordinate")]
    NonFiniteVertex,
    #[error("a triangle refers to a vertex that does not exist")]
    MissingVertex,
}

/// Reads a mesh file, choosing the format by extension.
pub fn read_mesh(path: &Path) -> Result<Mesh, MeshError> {
    if let Ok(mut read) = READ.lock()
        && !read.iter().any(|p| p == path)
    {
        read.push(path.to_path_buf());
    }
    let extension = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    if let Ok(meta) = std::fs::metadata(path)
        && meta.is_file()
        && meta.len() > MAX_MESH_BYTES
    {
        return Err(MeshError::TooLarge(meta.len()));
    }
    let read = || crate::diag::read_input(path).map_err(MeshError::Read);
    let mesh = match extension.as_deref() {
        Some("stl") => read_stl(&read()?)?,
        Some("obj") => read_obj(&read()?)?,
        Some(other) => return Err(MeshError::Unsupported { extension: other.to_string() }),
        None => return Err(MeshError::NoExtension),
    };
    validate(mesh)
}

fn read_stl(bytes: &[u8]) -> Result<Mesh, MeshError> {
    // A binary STL says how many triangles follow its 80-byte header: refuse a count over the
    // limit before the parser makes room for it (an ASCII file starts with `solid`, and so may
    // a binary one whose size then matches its count).
    if let Some(count) = bytes.get(80..84).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize) {
        let binary = !bytes.starts_with(b"solid") || bytes.len() == 84 + 50 * count;
        if binary && count > MAX_TRIANGLES {
            return Err(MeshError::TooManyTriangles(count));
        }
        if binary && bytes.len() < 84 + 50 * count {
            return Err(MeshError::StlTruncated);
        }
    }
    let mut cursor = std::io::Cursor::new(bytes);
    let stl = stl_io::read_stl(&mut cursor).map_err(|e| match e.kind() {
        std::io::ErrorKind::UnexpectedEof => MeshError::StlTruncated,
        _ => MeshError::Stl(e),
    })?;
    let vertices = stl.vertices.iter().map(|v| Pt3::new(f64::from(v[0]), f64::from(v[1]), f64::from(v[2]))).collect();
    let triangles = stl.faces.iter().map(|f| f.vertices.map(|i| u32::try_from(i).unwrap_or(u32::MAX))).collect();
    Ok(Mesh { vertices, triangles })
}

fn read_obj(bytes: &[u8]) -> Result<Mesh, MeshError> {
    let mut reader = std::io::BufReader::new(bytes);
    let options = tobj::LoadOptions { triangulate: true, single_index: true, ..Default::default() };
    let (models, _) =
        tobj::load_obj_buf(&mut reader, &options, |_| Err(tobj::LoadError::OpenFileFailed)).map_err(MeshError::Obj)?;
    let mut mesh = Mesh { vertices: Vec::new(), triangles: Vec::new() };
    for model in models {
        let base = u32::try_from(mesh.vertices.len()).map_err(|_| MeshError::TooManyVertices)?;
        let positions = &model.mesh.positions;
        mesh.vertices
            .extend(positions.chunks_exact(3).map(|p| Pt3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]))));
        mesh.triangles.extend(model.mesh.indices.chunks_exact(3).map(|t| [t[0] + base, t[1] + base, t[2] + base]));
    }
    Ok(mesh)
}

fn validate(mesh: Mesh) -> Result<Mesh, MeshError> {
    if mesh.triangles.is_empty() {
        return Err(MeshError::NoTriangles);
    }
    if mesh.triangles.len() > MAX_TRIANGLES {
        return Err(MeshError::TooManyTriangles(mesh.triangles.len()));
    }
    if mesh.vertices.iter().any(|v| !v.coords.iter().all(|c| c.is_finite())) {
        return Err(MeshError::NonFiniteVertex);
    }
    let count = mesh.vertices.len();
    if mesh.triangles.iter().flatten().any(|&i| i as usize >= count) {
        return Err(MeshError::MissingVertex);
    }
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_binary_stl_that_claims_too_many_triangles_is_refused_before_it_is_parsed() {
        let mut stl = vec![0u8; 84];
        stl[80..84].copy_from_slice(&1_000_000_000u32.to_le_bytes());
        assert!(matches!(read_stl(&stl), Err(MeshError::TooManyTriangles(1_000_000_000))));
        stl[80..84].copy_from_slice(&1000u32.to_le_bytes());
        assert!(matches!(read_stl(&stl), Err(MeshError::StlTruncated)));
        let message = MeshError::TooManyTriangles(1_000_000_000).to_string();
        assert!(message.contains("more than the 5000000 a mesh may have"), "{message}");
    }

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
        assert!(matches!(read_stl(b"not an stl"), Err(MeshError::StlTruncated)));
        let mut truncated = vec![0u8; 80];
        truncated.extend_from_slice(&1000u32.to_le_bytes());
        let error = read_stl(&truncated).unwrap_err();
        assert_eq!(error.to_string(), "it is not a valid STL file: it ends before its last triangle");
        assert!(matches!(validate(read_obj(b"v 0 0 0\n").unwrap()), Err(MeshError::NoTriangles)));
        let nan = read_obj(b"v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
        assert!(matches!(validate(nan.unwrap()), Err(MeshError::NonFiniteVertex)));
        let dangling = Mesh { vertices: vec![Pt3::origin(); 3], triangles: vec![[0, 1, 3]] };
        assert!(matches!(validate(dangling), Err(MeshError::MissingVertex)));
    }

    #[test]
    fn files_are_refused_by_extension_and_unreadable_ones_say_why() {
        let error = read_mesh(Path::new("part.dae")).unwrap_err();
        assert_eq!(error.to_string(), "`.dae` files are not supported; use STL or OBJ");
        assert!(matches!(read_mesh(Path::new("part")), Err(MeshError::NoExtension)));
        let error = read_mesh(Path::new("tests/data/no such mesh.stl")).unwrap_err();
        assert!(matches!(error, MeshError::Read(_)));
        assert!(error.to_string().starts_with("cannot read it: "), "{error}");
    }
}
