#!/usr/bin/env python3
"""tp's certified Booleans against manifold3d's exact mesh Booleans (the
outside oracle of issue 7) and the uniform-grid pipeline, in one run.

For each corpus model A: B = A rotated 30 degrees about (1,1,0) around its
centroid and shifted by 0.2 of its diagonal along x (the pair of
../shared/peers/bench_bool.py). For union, difference and intersection:

- manifold3d: the exact Boolean, timed (construction excluded, as there);
- tp: `tp boolean A B --op OP --eps-rel R --json`, timed (whole process);
- check, when tp certifies: same number of components and Euler
  characteristic as manifold3d's result, and the two-sided Hausdorff
  distance between the two meshes (sampled: every tp vertex and N random
  points on each surface, exact point-to-mesh distances by libigl) within
  tp's certified bound;
- the uniform pipeline at the same finest resolution for the union (libigl
  signed distance of A and B on a grid with tp's eps spacing, min, then
  scikit-image marching cubes) with its topology and time.

Exits non-zero if any certified tp result disagrees with manifold3d.

Usage (from the repository root, after `cargo build --release -p tp-cli`):
    bash ../shared/peers/setup.sh
    /tmp/tp-peers/venv/bin/python bench/boolean/compare.py [model ...]
Env: TP_MODELS (../shared/models), EPS (64: eps = diagonal / EPS),
     OPS (union,difference,intersection), SAMPLES (2000), TP (target/release/tp),
     UNIFORM (1: run the uniform pipeline for the union).
"""
import json, os, subprocess, sys, tempfile, time

HERE = os.path.dirname(os.path.abspath(__file__))
PEERS = os.environ.get("TP_PEERS", os.path.join(HERE, "../../../shared/peers"))
sys.path.insert(0, PEERS)
sys.path.insert(0, os.path.join(HERE, ".."))

import numpy as np  # noqa: E402
import igl  # noqa: E402
import manifold3d as m3  # noqa: E402
import skimage.measure as skm  # noqa: E402
import trimesh  # noqa: E402
from common import load, topology  # noqa: E402
import sampling  # noqa: E402

EPS = int(os.environ.get("EPS", "64"))
OPS = os.environ.get("OPS", "union,difference,intersection").split(",")
SAMPLES = int(os.environ.get("SAMPLES", "2000"))
TP = os.environ.get("TP", "target/release/tp")
UNIFORM = os.environ.get("UNIFORM", "1") == "1"


def rot_matrix(axis, deg):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    a = np.radians(deg)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * K @ K


def second_copy(V):
    c = V.mean(0)
    d = np.linalg.norm(V.max(0) - V.min(0))
    return (V - c) @ rot_matrix([1, 1, 0], 30).T + c + np.array([0.2 * d, 0, 0])


def write_obj(path, V, F):
    with open(path, "w") as f:
        for v in V:
            f.write("v %r %r %r\n" % (float(v[0]), float(v[1]), float(v[2])))
        for t in F:
            f.write(f"f {t[0] + 1} {t[1] + 1} {t[2] + 1}\n")


def manifold_of(V, F):
    return m3.Manifold(m3.Mesh(np.asarray(V, np.float32), np.asarray(F, np.uint32)))


def reference_error(*vertices):
    """How far manifold3d's exact result may lie from the exact result of
    the float64 inputs tp reads: manifold3d takes them rounded to float32
    (`manifold_of`), half an ulp, 2^-24 of each coordinate, at most."""
    return float(np.sqrt(3.0) * max(np.abs(V).max() for V in vertices) * 2.0 ** -24)


def to_vf(M):
    m = M.to_mesh()
    return np.asarray(m.vert_properties[:, :3], float), np.asarray(m.tri_verts, np.int64)


def hausdorff(V1, F1, V2, F2, rng):
    return sampling.hausdorff(V1, F1, V2, F2, rng, SAMPLES)


def tp_boolean(a, b, op, out):
    cmd = [TP, "boolean", a, b, "--op", op, "--eps-rel", repr(1.0 / EPS), "-o", out, "--json"]
    t = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t
    if p.returncode not in (0, 3):
        raise SystemExit(f"tp failed ({p.returncode}): {p.stderr}")
    return wall, json.loads(p.stdout)


def uniform_union(V, F, V2, F2, h):
    lo = np.minimum(V.min(0), V2.min(0)) - 2 * h
    hi = np.maximum(V.max(0), V2.max(0)) + 2 * h
    shape = tuple(int(np.ceil((hi[i] - lo[i]) / h)) + 1 for i in range(3))
    axes = [lo[i] + np.arange(shape[i]) * h for i in range(3)]
    X, Y, Z = np.meshgrid(*axes, indexing="ij")
    P = np.stack([X.ravel(), Y.ravel(), Z.ravel()], axis=1)
    t = time.perf_counter()
    kind = igl.SignedDistanceType.SIGNED_DISTANCE_TYPE_PSEUDONORMAL
    s1 = igl.signed_distance(P, V, F, kind)[0]
    s2 = igl.signed_distance(P, V2, F, kind)[0]
    S = np.minimum(s1, s2).reshape(shape).astype(np.float32)
    mv, mf, _, _ = skm.marching_cubes(S, 0.0, method="lewiner")
    return time.perf_counter() - t, topology(mv, mf), shape


def main():
    names = sys.argv[1:] or ["eight", "fertility", "armadillo-igl"]
    rng = np.random.default_rng(7)
    tmp = tempfile.mkdtemp(prefix="tp-bool-")
    wrong = 0
    rows = []
    for name in names:
        V, F = load(name)
        V2 = second_copy(V)
        pa, pb = os.path.join(tmp, f"{name}-a.obj"), os.path.join(tmp, f"{name}-b.obj")
        write_obj(pa, V, F)
        write_obj(pb, V2, F)
        A, B = manifold_of(V, F), manifold_of(V2, F)
        # The enum, not its text (which manifold3d 4 changed to "No error").
        if A.status() != m3.Error.NoError or B.status() != m3.Error.NoError:
            print(f"{name}: manifold3d rejects the input (A: {A.status()}, B: {B.status()}); skipped")
            continue
        for op in OPS:
            t = time.perf_counter()
            R = {"union": lambda: A + B, "difference": lambda: A - B, "intersection": lambda: A ^ B}[op]()
            RV, RF = to_vf(R)
            t_m3 = time.perf_counter() - t
            ref = topology(RV, RF, merge=False)
            out = os.path.join(tmp, f"{name}-{op}.obj")
            t_tp, rep = tp_boolean(pa, pb, op, out)
            mesh = rep["mesh"]
            row = dict(model=name, op=op, manifold3d_s=t_m3, tp_s=t_tp, tp_seconds=rep["seconds"],
                       certified=rep["certified"], bound=rep["hausdorff_bound"],
                       m3_components=ref["components"], m3_euler=ref["euler"],
                       tp_components=mesh["components"], tp_euler=mesh["euler"])
            if rep["certified"]:
                tm = trimesh.load(out, force="mesh", process=False)
                h = hausdorff(np.asarray(tm.vertices), np.asarray(tm.faces), RV, RF, rng)
                row["hausdorff"] = h
                ok = (mesh["components"] == ref["components"] and mesh["euler"] == ref["euler"]
                      and h <= rep["hausdorff_bound"] + reference_error(V, V2))
                row["agrees"] = ok
                wrong += 0 if ok else 1
            if UNIFORM and op == "union":
                t_u, topo_u, shape = uniform_union(V, F, V2, F, rep["eps"])
                row.update(uniform_s=t_u, uniform_grid=list(shape), uniform_components=topo_u["components"],
                           uniform_euler=topo_u["euler"])
            rows.append(row)
            print(json.dumps(row), flush=True)
    print()
    print(f"{'model':14} {'op':12} {'m3 s':>7} {'tp s':>7} {'tp/m3':>7} {'cert':>5} {'comps':>9} {'euler':>11} "
          f"{'hausdorff':>10} {'bound':>8} {'uniform s':>9} {'uniform comps/euler':>20}")
    for r in rows:
        print(f"{r['model']:14} {r['op']:12} {r['manifold3d_s']:7.3f} {r['tp_seconds']:7.3f} "
              f"{r['tp_seconds'] / max(r['manifold3d_s'], 1e-9):7.1f} {str(r['certified']):>5} "
              f"{r['tp_components']:>4}/{r['m3_components']:<4} {r['tp_euler']:>5}/{r['m3_euler']:<5} "
              f"{r.get('hausdorff', float('nan')):10.5f} {r['bound']:8.5f} "
              f"{r.get('uniform_s', float('nan')):9.3f} "
              f"{str(r.get('uniform_components', '')) + '/' + str(r.get('uniform_euler', '')):>20}")
    if wrong:
        raise SystemExit(f"{wrong} certified results disagree with manifold3d")
    checked = sum(1 for r in rows if "agrees" in r)
    if not checked:
        raise SystemExit("no certified result was compared with manifold3d")
    print("every certified result agrees with manifold3d (components, Euler characteristic, Hausdorff within the bound)")


if __name__ == "__main__":
    main()
