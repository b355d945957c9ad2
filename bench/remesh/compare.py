#!/usr/bin/env python3
"""tp remesh against pymeshlab's isotropic explicit remeshing at the same
vertex count, both sides in one run, every output judged the same way
(issue 20).

For each corpus model: tp remesh at its default edge length (the input's
mean edge length) and feature angle 45 degrees; then pymeshlab's
`meshing_isotropic_explicit_remeshing` (10 iterations, feature angle 45,
its surface-distance check on) at tp's edge length, rerun once with the
length scaled so that its vertex count matches tp's. For both: vertices,
time, the smallest angle and the shares of angles under 20 and 10
degrees (computed here), the topology change against the input,
faces in self-intersections (pymeshlab's per-face test, confirmed
exactly as in `bench/simplify/compare.py`) and the
two-sided Hausdorff distance to the input (as in
`bench/simplify/compare.py`), as a fraction of the diagonal; for tp also
its certified bound.

Exits non-zero if a certified tp output changes the topology, has a
self-intersection, or is farther from its input than its bound.

Usage (from the repository root, after `cargo build --release -p tp-cli`):
    /tmp/tp-peers/venv/bin/python bench/remesh/compare.py [model ...]
Env: TP_MODELS, SAMPLES (20000), TP (target/release/tp), TP_ARGS.
"""
import json, os, subprocess, sys, tempfile, time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "../simplify"))
import compare as simplify  # noqa: E402  (its helpers and the peers' common.py)

import numpy as np  # noqa: E402
import trimesh  # noqa: E402
from common import load, topology  # noqa: E402

TP = os.environ.get("TP", "target/release/tp")
TP_ARGS = os.environ.get("TP_ARGS", "").split()
DEFAULT = ["tray-bottom", "rocker-arm", "fandisk", "armadillo-igl", "fertility"]


def angles(V, F):
    """Every corner angle of every triangle, in degrees."""
    P = V[F]
    out = []
    for i in range(3):
        a, b, c = P[:, i], P[:, (i + 1) % 3], P[:, (i + 2) % 3]
        u, v = b - a, c - a
        cos = (u * v).sum(1) / np.maximum(np.linalg.norm(u, axis=1) * np.linalg.norm(v, axis=1), 1e-300)
        out.append(np.degrees(np.arccos(np.clip(cos, -1.0, 1.0))))
    return np.concatenate(out)


def pymeshlab_remesh(V, F, length):
    import pymeshlab
    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(V, F.astype(np.int32)))
    t = time.perf_counter()
    ms.meshing_isotropic_explicit_remeshing(iterations=10, targetlen=pymeshlab.PureValue(length), featuredeg=45.0)
    secs = time.perf_counter() - t
    cm = ms.current_mesh()
    return secs, np.asarray(cm.vertex_matrix(), float), np.asarray(cm.face_matrix(), np.int64)


def main():
    rng = np.random.default_rng(21)
    tmp = tempfile.mkdtemp(prefix="tp-remesh-")
    rows, bad = [], 0
    for name in sys.argv[1:] or DEFAULT:
        V, F = load(name)
        tin = topology(V, F)
        diag = float(np.linalg.norm(V.max(0) - V.min(0)))
        out = os.path.join(tmp, name + ".obj")
        cmd = [TP, "remesh", os.path.join(simplify.MODELS, name + ".obj"), "-o", out, "--json", "-q"] + TP_ARGS
        t = time.perf_counter()
        p = subprocess.run(cmd, capture_output=True, text=True)
        wall = time.perf_counter() - t
        if p.returncode not in (0, 3):
            raise SystemExit(f"tp failed ({p.returncode}): {p.stderr}")
        rep = json.loads(p.stdout)
        tm = trimesh.load(out, force="mesh", process=False)
        TV, TF = np.asarray(tm.vertices, float), np.asarray(tm.faces, np.int64)
        length = rep["edge_length"]
        secs, PV, PF = pymeshlab_remesh(V, F, length)
        # Once more at the length that should give tp's vertex count.
        length2 = length * (len(PV) / max(len(TV), 1)) ** 0.5
        secs, PV, PF = pymeshlab_remesh(V, F, length2)
        for label, s, OV, OF, r in (("tp remesh", wall, TV, TF, rep),
                                    (f"pymeshlab isotropic (length {length2:.3g})", secs, PV, PF, None)):
            t = topology(OV, OF)
            a = angles(OV, OF)
            same = (t["components"], t["genus"], t["closed"]) == (tin["components"], tin["genus"], tin["closed"])
            row = dict(model=name, tool=label, vertices=int(len(np.unique(OF))), seconds=s, topology_kept=same,
                       genus=t["genus"], components=t["components"], min_angle=float(a.min()),
                       under20=float((a < 20).mean()), under10=float((a < 10).mean()),
                       hausdorff=simplify.hausdorff(OV, OF, V, F, rng) / diag)
            row["self_intersecting_faces"], row["flagged_by_pymeshlab"] = simplify.self_intersecting_faces(OV, OF)
            if r is not None:
                bad += simplify.verdict(row, r, same, diag)
            rows.append(row)
            print(json.dumps(row), flush=True)
    print()
    print(f"{'model':14} {'tool':36} {'verts':>7} {'s':>7} {'topo':>5} {'min':>5} {'<20':>6} {'<10':>6} "
          f"{'selfx':>6} {'hausdorff':>10} {'bound':>9}")
    for r in rows:
        print(f"{r['model']:14} {r['tool']:36} {r['vertices']:7} {r['seconds']:7.2f} "
              f"{'kept' if r['topology_kept'] else 'LOST':>5} {r['min_angle']:5.1f} {100 * r['under20']:5.1f}% "
              f"{100 * r['under10']:5.1f}% {r['self_intersecting_faces']:6} {r['hausdorff']:10.2e} "
              f"{r.get('bound', float('nan')):9.2e}")
    print("(hausdorff and bound as fractions of the input's bounding-box diagonal)")
    if bad:
        raise SystemExit(f"{bad} certified tp outputs broke their certificate")


if __name__ == "__main__":
    main()
