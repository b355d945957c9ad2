#!/usr/bin/env python3
"""tp simplify against the peers' decimators at the same triangle count,
both sides in one run, every output judged the same way (issue 20).

For each corpus model and ratio (10% and 1% of the triangles):

- peers: fast_simplification, pymeshlab quadric edge collapse (with and
  without `preservetopology`), open3d quadric decimation and
  meshoptimizer's `simplify` when they are installed;
- tp: `tp simplify IN --triangles N --json` (whole process timed);
- for every output: triangles, time, the topology change against the
  input (components, genus, closed; `../shared/peers/common.py`), faces in
  self-intersections (pymeshlab's per-face test, an outside tool for tp's
  output too, each candidate confirmed in exact rational arithmetic by
  `exact_selfx.py`) and the two-sided Hausdorff distance to the input (every
  output vertex, the input's vertices and SAMPLES random points on each
  surface, exact point-to-mesh distances by libigl), as a fraction of the
  input's bounding-box diagonal; for tp also its certified bound.

Exits non-zero if a certified tp output changes the topology, has a
self-intersection, or is farther from its input than its bound.

Usage (from the repository root, after `cargo build --release -p tp-cli`):
    bash ../shared/peers/setup.sh
    /tmp/tp-peers/venv/bin/python bench/simplify/compare.py [model ...]
Env: TP_MODELS (../shared/models), RATIOS (0.1,0.01), SAMPLES (20000),
     TP (target/release/tp), TP_ARGS (extra arguments for tp simplify).
"""
import json, os, subprocess, sys, tempfile, time

HERE = os.path.dirname(os.path.abspath(__file__))
PEERS = os.environ.get("TP_PEERS", os.path.join(HERE, "../../../shared/peers"))
sys.path.insert(0, PEERS)
sys.path.insert(0, os.path.join(HERE, ".."))

import numpy as np  # noqa: E402
import trimesh  # noqa: E402
from common import load, topology  # noqa: E402
import sampling  # noqa: E402

MODELS = os.environ.get("TP_MODELS", os.path.join(HERE, "../../../shared/models"))
RATIOS = [float(r) for r in os.environ.get("RATIOS", "0.1,0.01").split(",")]
SAMPLES = int(os.environ.get("SAMPLES", "20000"))
TP = os.environ.get("TP", "target/release/tp")
TP_ARGS = os.environ.get("TP_ARGS", "").split()
DEFAULT = ["armadillo-igl", "fertility", "igea", "rocker-arm", "tray-bottom", "botijo"]


def hausdorff(V1, F1, V2, F2, rng):
    return sampling.hausdorff(V1, F1, V2, F2, rng, SAMPLES)


def verdict(row, rep, same, diag):
    """Adds tp's certificate to `row`; whether a certified output broke
    it (topology changed, a self-intersection, or farther than its bound)."""
    row.update(certified=rep["certified"], bound=rep["hausdorff_bound"] / diag)
    wrong = rep["certified"] and (not same or row["self_intersecting_faces"] > 0 or row["hausdorff"] > row["bound"])
    if wrong:
        row["wrong"] = True
    return wrong


def self_intersecting_faces(V, F):
    """Faces in self-intersections: pymeshlab's per-face test (floating
    point; it flags nearly coplanar neighbours) confirmed exactly
    (`exact_selfx.py`). Returns (confirmed, flagged)."""
    import pymeshlab
    from exact_selfx import confirmed_faces
    if len(F) == 0:
        return 0, 0
    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(np.asarray(V, float), np.asarray(F, np.int32)))
    ms.compute_selection_by_self_intersections_per_face()
    flagged = np.where(ms.current_mesh().face_selection_array())[0].tolist()
    return confirmed_faces(np.asarray(V, float), np.asarray(F, np.int64), flagged), len(flagged)


def peers(V, F, target):
    out = []
    try:
        import fast_simplification as fs
        out.append(("fast_simplification", lambda: fs.simplify(
            V.astype(np.float32), F.astype(np.int32), target_reduction=1 - target / len(F))))
    except ImportError:
        print("fast_simplification unavailable")
    try:
        import pymeshlab

        def pm(preserve):
            def run():
                ms = pymeshlab.MeshSet()
                ms.add_mesh(pymeshlab.Mesh(V, F.astype(np.int32)))
                ms.meshing_decimation_quadric_edge_collapse(
                    targetfacenum=target, preservetopology=preserve, preserveboundary=True, qualitythr=0.3)
                cm = ms.current_mesh()
                return cm.vertex_matrix(), cm.face_matrix()
            return run
        out.append(("pymeshlab quadric", pm(False)))
        out.append(("pymeshlab quadric, preservetopology", pm(True)))
    except ImportError:
        print("pymeshlab unavailable")
    try:
        import open3d as o3d

        def o3d_run():
            m = o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(V), o3d.utility.Vector3iVector(F.astype(np.int32)))
            s = m.simplify_quadric_decimation(target)
            return np.asarray(s.vertices), np.asarray(s.triangles)
        out.append(("open3d quadric", o3d_run))
    except ImportError:
        print("open3d unavailable")
    try:
        import meshoptimizer as mo

        def mo_run():
            idx = F.astype(np.uint32).ravel()
            kept = np.zeros(len(idx), np.uint32)
            n = mo.simplify(kept, idx, V.astype(np.float32), target_index_count=3 * target, target_error=1.0)
            G = kept[:n].reshape(-1, 3).astype(np.int64)
            used, G = np.unique(G, return_inverse=True)
            return V[used], G.reshape(-1, 3)
        out.append(("meshoptimizer simplify", mo_run))
    except Exception as e:  # noqa: BLE001  (any import or API mismatch)
        print("meshoptimizer unavailable:", e)
    return out


def tp_run(path, target, out):
    cmd = [TP, "simplify", path, "--triangles", str(target), "-o", out, "--json", "-q"] + TP_ARGS
    t = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t
    if p.returncode not in (0, 3):
        raise SystemExit(f"tp failed ({p.returncode}): {p.stderr}")
    rep = json.loads(p.stdout)
    tm = trimesh.load(out, force="mesh", process=False)
    return wall, rep, np.asarray(tm.vertices, float), np.asarray(tm.faces, np.int64)


def main():
    rng = np.random.default_rng(20)
    tmp = tempfile.mkdtemp(prefix="tp-simplify-")
    rows, bad = [], 0
    for name in sys.argv[1:] or DEFAULT:
        V, F = load(name)
        tin = topology(V, F)
        diag = float(np.linalg.norm(V.max(0) - V.min(0)))
        for ratio in RATIOS:
            target = max(4, int(round(len(F) * ratio)))
            runs = []
            for label, fn in peers(V, F, target):
                t = time.perf_counter()
                OV, OF = fn()
                runs.append((label, time.perf_counter() - t, np.asarray(OV, float), np.asarray(OF, np.int64), None))
            out = os.path.join(tmp, f"{name}-{ratio}.obj")
            wall, rep, OV, OF = tp_run(os.path.join(MODELS, name + ".obj"), target, out)
            runs.append(("tp simplify", wall, OV, OF, rep))
            for label, secs, OV, OF, rep in runs:
                t = topology(OV, OF)
                same = (t["components"], t["genus"], t["closed"]) == (tin["components"], tin["genus"], tin["closed"])
                row = dict(model=name, ratio=ratio, tool=label, triangles=int(len(OF)), seconds=secs,
                           topology_kept=same, genus=t["genus"], components=t["components"],
                           nonmanifold_edges=t["nonmanifold_edges"], boundary_edges=t["boundary_edges"],
                           hausdorff=hausdorff(OV, OF, V, F, rng) / diag)
                row["self_intersecting_faces"], row["flagged_by_pymeshlab"] = self_intersecting_faces(OV, OF)
                if rep is not None:
                    row["target_reached"] = rep["target_reached"]
                    bad += verdict(row, rep, same, diag)
                rows.append(row)
                print(json.dumps(row), flush=True)
    print()
    print(f"{'model':14} {'ratio':>5} {'tool':38} {'tris':>7} {'s':>8} {'topo':>5} {'selfx':>6} "
          f"{'hausdorff':>10} {'bound':>9}")
    for r in rows:
        print(f"{r['model']:14} {r['ratio']:5} {r['tool']:38} {r['triangles']:7} {r['seconds']:8.3f} "
              f"{'kept' if r['topology_kept'] else 'LOST':>5} {r['self_intersecting_faces']:6} "
              f"{r['hausdorff']:10.2e} {r.get('bound', float('nan')):9.2e}")
    print("(hausdorff and bound as fractions of the input's bounding-box diagonal)")
    if bad:
        raise SystemExit(f"{bad} certified tp outputs broke their certificate")


if __name__ == "__main__":
    main()
