"""The two-sided Hausdorff distance between triangle meshes that every
comparison in `bench/` measures the same way: every vertex of each mesh
and `samples` random points on each surface (trimesh), with exact
point-to-mesh distances to the other (libigl)."""
import numpy as np
import igl
import trimesh


def surface_points(V, F, n, rng):
    tm = trimesh.Trimesh(V, F, process=False)
    pts, _ = trimesh.sample.sample_surface(tm, n, seed=int(rng.integers(1 << 31)))
    return np.asarray(pts, float)


def one_sided(P, V, F):
    """The largest distance from a point of `P` to the mesh (V, F)."""
    d2, _, _ = igl.point_mesh_squared_distance(P, V, F.astype(np.int64))
    return float(np.sqrt(d2.max())) if len(d2) else 0.0


def hausdorff(V1, F1, V2, F2, rng, samples):
    """Two-sided, sampled both ways; infinite if one mesh is empty."""
    if len(F1) == 0 or len(F2) == 0:
        return float("inf")
    a = np.vstack([V1, surface_points(V1, F1, samples, rng)])
    b = np.vstack([V2, surface_points(V2, F2, samples, rng)])
    return max(one_sided(a, V2, F2), one_sided(b, V1, F1))
