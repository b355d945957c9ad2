#!/usr/bin/env python3
"""Sharp features (issue 21): tp's certified extraction with and without
feature vertices, against the exact surface, in one run.

For each shape and eps-rel: `tp extract --json` with features and flat
cells (the default, "sharp"), with features and every surface cell of
eps (`--no-flat-cells`, "eps"), and with neither ("plain"); the
triangles, the certified bound, and the two-sided Hausdorff distance to
the exact surface, measured both ways (sampling.py's exact
point-to-mesh distances): output -> exact from every output vertex and
random points on the output; exact -> output from every exact vertex,
random points on the exact surface and points every 1/50 of the plain
run's bound along its sharp edges (dihedral angle above 30 degrees),
where chamfers are largest. Distances are given as fractions of the
plain run's bound (an eps cell's diagonal, what the user asked for),
since a flat cell's measured bound can be far smaller; "within bound"
says both lie within the run's own certified bound. The exact surfaces: the turned box
and the octahedron in closed form, the box minus a turned cylinder as
manifold3d's exact Boolean of a 1,024-sided cylinder (0.2 * (1 - cos(pi /
1024)) = 1e-6 from the round one), the corpus meshes themselves (their own
signed distance is what tp extracts). Where manifold3d gives the exact
result (the box minus cylinder), its triangle count is listed too.

Usage (from the repository root, after `cargo build --release -p tp-cli`):
    bash ../shared/peers/setup.sh
    /tmp/tp-peers/venv/bin/python bench/features/compare.py [shape ...]
Env: TP_MODELS (../shared/models), EPS (64,256), SAMPLES (20000),
     TP (target/release/tp).
"""
import json, os, subprocess, sys, tempfile, time

HERE = os.path.dirname(os.path.abspath(__file__))
PEERS = os.environ.get("TP_PEERS", os.path.join(HERE, "../../../shared/peers"))
sys.path.insert(0, PEERS)
sys.path.insert(0, os.path.join(HERE, ".."))

import numpy as np  # noqa: E402
import trimesh  # noqa: E402
import sampling  # noqa: E402

MODELS = os.environ.get("TP_MODELS", os.path.join(HERE, "../../../shared/models"))
EPS = [int(e) for e in os.environ.get("EPS", "64,256").split(",")]
SAMPLES = int(os.environ.get("SAMPLES", "20000"))
TP = os.environ.get("TP", "target/release/tp")

BOX = [1.0, 0.7, 0.5]
TURN = ([0.3, 0.5, 1.0], 17.0)


def rot_matrix(axis, deg):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    a = np.radians(deg)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * K @ K


def box_mesh(size, R):
    t = trimesh.creation.box(extents=size)
    return np.asarray(t.vertices) @ R.T, np.asarray(t.faces)


def octahedron(R):
    V = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
    F = []
    for sx, x in ((1, 0), (-1, 1)):
        for sy, y in ((1, 2), (-1, 3)):
            for sz, z in ((1, 4), (-1, 5)):
                F.append([x, y, z] if sx * sy * sz > 0 else [x, z, y])
    return V @ R.T, np.array(F)


def write_obj(path, V, F):
    with open(path, "w") as f:
        f.writelines(f"v {float(x)!r} {float(y)!r} {float(z)!r}\n" for x, y, z in V)
        f.writelines(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in F)


def box_minus_cylinder():
    import manifold3d as m3
    axis, deg = [1.0, 0.2, 0.0], 17.0
    box = m3.Manifold.cube(BOX, center=True)
    cyl = m3.Manifold.cylinder(2.0, 0.2, 0.2, 1024, center=True)
    R = rot_matrix(axis, deg)
    M = np.eye(4)[:3]
    M[:, :3] = R
    cut = box - cyl.transform(M)
    mesh = cut.to_mesh()
    V, F = np.asarray(mesh.vert_properties)[:, :3], np.asarray(mesh.tri_verts)
    scene = {"difference": [{"box": {"size": BOX}}, {"transform": {
        "rotate": {"axis": axis, "degrees": deg},
        "node": {"cylinder": {"radius": 0.2, "height": 2.0}}}}]}
    return scene, V, F, len(F)


def shapes(tmp):
    """(name, tp input path, exact V, exact F, manifold3d triangles)."""
    R = rot_matrix(*TURN)
    box = os.path.join(tmp, "box.json")
    with open(box, "w") as f:
        json.dump({"transform": {"rotate": {"axis": TURN[0], "degrees": TURN[1]},
                                 "node": {"box": {"size": BOX}}}}, f)
    yield ("turned box", box, *box_mesh(BOX, R), None)
    scene, V, F, n = box_minus_cylinder()
    cut = os.path.join(tmp, "cut.json")
    with open(cut, "w") as f:
        json.dump(scene, f)
    yield ("box - cylinder", cut, V, F, n)
    V, F = octahedron(rot_matrix([1.0, 0.4, 0.2], 23.0))
    octa = os.path.join(tmp, "octahedron.obj")
    write_obj(octa, V, F)
    yield ("octahedron", octa, V, F, None)
    for name in ["tray-bottom", "adis16480", "fandisk", "featuretype", "rocker-arm"]:
        path = os.path.join(MODELS, name + ".obj")
        if os.path.exists(path):
            t = trimesh.load(path, process=False, force="mesh")
            yield (name, path, np.asarray(t.vertices, float), np.asarray(t.faces), None)


def sharp_edge_points(V, F, step):
    """Points every `step` along the edges whose dihedral angle exceeds 30
    degrees."""
    t = trimesh.Trimesh(V, F, process=False)
    angles = t.face_adjacency_angles
    edges = t.face_adjacency_edges[angles > np.radians(30)]
    pts = [V]
    for a, b in edges:
        n = max(2, int(np.ceil(np.linalg.norm(V[b] - V[a]) / step)) + 1)
        s = np.linspace(0, 1, n)[:, None]
        pts.append(V[a] * (1 - s) + V[b] * s)
    return np.vstack(pts)


def run_tp(path, eps, out, extra):
    t = time.perf_counter()
    p = subprocess.run([TP, "extract", path, "-o", out, "--eps-rel", f"1/{eps}", "--json", "-q"]
                       + extra, capture_output=True, text=True)
    secs = time.perf_counter() - t
    if p.returncode not in (0, 3):
        sys.exit(f"tp failed on {path}: {p.stderr}")
    return json.loads(p.stdout), secs


def main():
    wanted = set(sys.argv[1:])
    rng = np.random.default_rng(7)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name, path, V, F, exact_tris in shapes(tmp):
            if wanted and name not in wanted:
                continue
            for eps in EPS:
                for mode, extra in (("plain", ["--no-features", "--no-flat-cells"]),
                                    ("eps", ["--no-flat-cells"]), ("sharp", [])):
                    out = os.path.join(tmp, "out.obj")
                    rep, secs = run_tp(path, eps, out, extra)
                    t = trimesh.load(out, process=False, force="mesh")
                    OV, OF = np.asarray(t.vertices, float), np.asarray(t.faces)
                    bound = rep["hausdorff_bound"]
                    # The plain run's bound (an eps cell's diagonal) is the
                    # scale the distances are given in: a flat cell's bound
                    # can be far smaller.
                    if mode == "plain":
                        ref = bound
                    a = np.vstack([OV, sampling.surface_points(OV, OF, SAMPLES, rng)])
                    b = np.vstack([sharp_edge_points(V, F, ref / 50),
                                   sampling.surface_points(V, F, SAMPLES, rng)])
                    out_exact = sampling.one_sided(a, V, F)
                    exact_out = sampling.one_sided(b, OV, OF)
                    feats = rep.get("features", {})
                    # Within the certificate's bound, up to the rounding of
                    # the sampled distances.
                    within = max(out_exact, exact_out) <= bound + 1e-9 * ref
                    rows.append((name, eps, mode, len(F), len(OF), exact_tris, bound, ref,
                                 out_exact, exact_out, within, rep["certified"], secs))
                    print(f"{name:14} 1/{eps:<4} {mode:5} input {len(F):>7,} out {len(OF):>8,} "
                          f"bound {bound:.4g} (eps {ref:.4g})  out->exact {out_exact / ref:.3f}  "
                          f"exact->out {exact_out / ref:.3f} (of eps's bound)  within {within}  "
                          f"certified {rep['certified']}  feature vertices {feats.get('vertices', 0)} "
                          f"face points {feats.get('face_points', 0)} fallbacks {feats.get('fallbacks', 0)}  "
                          f"{secs:.2f} s", flush=True)
    print("\n| shape | eps-rel | mode | input triangles | output triangles | manifold3d | "
          "bound (eps's) | output -> exact / eps's | exact -> output / eps's | within bound | "
          "certified | seconds |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for (name, eps, mode, n_in, n_out, m3, bound, ref, oe, eo, within, cert, secs) in rows:
        print(f"| {name} | 1/{eps} | {mode} | {n_in:,} | {n_out:,} | {m3 if m3 else '-'} | "
              f"{bound:.3g} ({ref:.3g}) | {oe / ref:.3f} | {eo / ref:.3f} | {within} | {cert} | "
              f"{secs:.2f} |")


if __name__ == "__main__":
    main()
