//! Checks shared by the fuzz targets.

use tp_mesh::io::{read_mesh_bytes, write_mesh_to, Encoding, Format};
use tp_mesh::Mesh;

/// Checks what a reader returned, independently of [`Mesh::new`]: a mesh
/// that was read (possibly empty) has finite coordinates and in-range
/// indices, and survives an exact PLY round trip.
///
/// # Panics
/// On any violation: that is the crash the fuzzer reports.
pub fn check(result: Result<Mesh, tp_mesh::io::ReadError>) {
    let mesh = match result {
        Ok(mesh) => mesh,
        Err(err) => {
            // Errors must display without panicking.
            let _ = err.to_string();
            return;
        }
    };
    // A file without triangles is the empty mesh (a valid answer); the
    // rest holds for it too.
    let n = mesh.positions().len();
    for (v, p) in mesh.positions().iter().enumerate() {
        assert!(
            p.x.is_finite() && p.y.is_finite() && p.z.is_finite(),
            "vertex {v} is not finite: {p}"
        );
    }
    for (t, tri) in mesh.triangles().iter().enumerate() {
        for &i in tri {
            assert!((i as usize) < n, "triangle {t} refers to vertex {i} of {n}");
        }
    }
    let mut bytes = Vec::new();
    write_mesh_to(&mut bytes, &mesh, Format::Ply, Encoding::Binary).expect("ply write");
    let back = read_mesh_bytes(&bytes, Format::Ply).expect("ply read back");
    assert!(back == mesh, "ply round trip changed the mesh");
}
