#!/usr/bin/env python3
"""tp's certified Booleans of touching and coincident solids against
manifold3d (the outside oracle of issue 23, ADR 0011), with timings.

Pairs of meshes that share vertices exactly, as exported CAD parts do:
unit cubes sharing a face, an edge or a corner; a 12-sided prism minus a
narrower one of the same height (coplanar caps); a cube minus two cubes
moved diagonally, all three of one height (coplanar tops and bottoms).
Each also turned off the axes (the same rotation applied to every vertex,
so shared vertices stay shared). For union, difference and intersection
(the posts: difference of the cut by the second cube): when tp certifies,
the same components and Euler characteristic as manifold3d's result and
the two-sided Hausdorff distance within tp's bound (plus how far
manifold3d's float32 copy of the inputs moves its exact result,
`compare.reference_error`).

Exits non-zero if a certified result disagrees, or if nothing was
compared. Usage (from the repository root):
    /tmp/tp-peers/venv/bin/python bench/boolean/contacts.py
Env: TP (target/release/tp), EPS (128: eps = diagonal / EPS), SAMPLES.
"""
import json, os, sys, tempfile, time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import compare  # noqa: E402  (its helpers: tp_boolean, hausdorff, manifold_of, ...)
from common import topology  # noqa: E402

compare.EPS = int(os.environ.get("EPS", "128"))


def cube(at):
    """A unit cube at `at`, each face cut along the diagonal from its lowest
    corner to its highest (two cubes sharing a face share its triangles)."""
    V = np.array([[i - 0.5, j - 0.5, k - 0.5] for i in (0, 1) for j in (0, 1) for k in (0, 1)], float)
    V += np.asarray(at, float)
    v = lambda i, j, k: 4 * i + 2 * j + k  # noqa: E731
    quads = [(v(0, 0, 0), v(0, 0, 1), v(0, 1, 1), v(0, 1, 0)), (v(1, 0, 0), v(1, 1, 0), v(1, 1, 1), v(1, 0, 1)),
             (v(0, 0, 0), v(1, 0, 0), v(1, 0, 1), v(0, 0, 1)), (v(0, 1, 0), v(0, 1, 1), v(1, 1, 1), v(1, 1, 0)),
             (v(0, 0, 0), v(0, 1, 0), v(1, 1, 0), v(1, 0, 0)), (v(0, 0, 1), v(1, 0, 1), v(1, 1, 1), v(0, 1, 1))]
    F = [t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))]
    return V, np.array(F, np.int64)


def prism(r, h, n=12):
    V = [[0, 0, -h / 2], [0, 0, h / 2]]
    for i in range(n):
        a = 2 * np.pi * i / n
        V += [[r * np.cos(a), r * np.sin(a), -h / 2], [r * np.cos(a), r * np.sin(a), h / 2]]
    F = []
    for i in range(n):
        a, b = 2 + 2 * i, 2 + 2 * ((i + 1) % n)
        F += [(0, b, a), (1, a + 1, b + 1), (a, b, b + 1), (a, b + 1, a + 1)]
    return np.array(V, float), np.array(F, np.int64)


def turned(V):
    return V @ compare.rot_matrix([1, 2, 3], 37).T


def cases():
    face, edge, corner = cube([1, 0, 0]), cube([1, 1, 0]), cube([1, 1, 1])
    a = cube([0, 0, 0])
    out = []
    for turn in (False, True):
        f = turned if turn else (lambda V: V)
        tag = " turned" if turn else ""
        for name, b in (("shared face", face), ("shared edge", edge), ("shared corner", corner)):
            out.append((name + tag, (f(a[0]), a[1]), (f(b[0]), b[1]), ("union", "difference", "intersection")))
        outer, inner = prism(1.0, 1.0), prism(0.8, 1.0)
        out.append(("prism minus prism" + tag, (f(outer[0]), outer[1]), (f(inner[0]), inner[1]),
                    ("difference", "union", "intersection")))
        moved = cube([0.3, 0.3, 0])
        out.append(("cut of one height" + tag, (f(a[0]), a[1]), (f(moved[0]), moved[1]),
                    ("difference", "intersection")))
    return out


def main():
    rng = np.random.default_rng(23)
    tmp = tempfile.mkdtemp(prefix="tp-contacts-")
    rows, wrong = [], 0
    for k, (name, (VA, FA), (VB, FB), ops) in enumerate(cases()):
        pa, pb = os.path.join(tmp, f"{k}-a.obj"), os.path.join(tmp, f"{k}-b.obj")
        compare.write_obj(pa, VA, FA)
        compare.write_obj(pb, VB, FB)
        A, B = compare.manifold_of(VA, FA), compare.manifold_of(VB, FB)
        for op in ops:
            t = time.perf_counter()
            R = {"union": lambda: A + B, "difference": lambda: A - B, "intersection": lambda: A ^ B}[op]()
            RV, RF = compare.to_vf(R)
            t_m3 = time.perf_counter() - t
            ref = topology(RV, RF, merge=False) if len(RF) else {"components": 0, "euler": 0}
            out = os.path.join(tmp, f"{k}-{op}.obj")
            _, rep = compare.tp_boolean(pa, pb, op, out)
            mesh = rep["mesh"]
            row = dict(case=name, op=op, m3_s=t_m3, tp_s=rep["seconds"], certified=rep["certified"],
                       uncertified=rep["uncertified_cells"], bound=rep["hausdorff_bound"],
                       m3=(ref["components"], ref["euler"]), tp=(mesh["components"], mesh["euler"]))
            if rep["certified"]:
                ok = row["m3"] == row["tp"]
                if ok and len(RF):
                    import trimesh
                    tm = trimesh.load(out, force="mesh", process=False)
                    h = compare.hausdorff(np.asarray(tm.vertices), np.asarray(tm.faces), RV, RF, rng)
                    row["hausdorff"] = h
                    # (manifold3d's result is exact for the inputs rounded
                    # to float32: a flat cell's bound can be smaller.)
                    ok = h <= rep["hausdorff_bound"] + compare.reference_error(VA, VB)
                row["agrees"] = ok
                wrong += 0 if ok else 1
            rows.append(row)
            print(json.dumps(row), flush=True)
    print()
    print(f"{'case':26} {'op':12} {'m3 s':>7} {'tp s':>7} {'cert':>5} {'uncert':>7} {'comps/euler tp':>15} "
          f"{'m3':>9} {'hausdorff':>10} {'bound':>8}")
    for r in rows:
        print(f"{r['case']:26} {r['op']:12} {r['m3_s']:7.3f} {r['tp_s']:7.3f} {str(r['certified']):>5} "
              f"{r['uncertified']:>7} {str(r['tp']):>15} {str(r['m3']):>9} "
              f"{r.get('hausdorff', float('nan')):10.5f} {r['bound']:8.5f}")
    checked = sum(1 for r in rows if "agrees" in r)
    print(f"{checked} of {len(rows)} certified and compared; {wrong} disagree")
    if wrong:
        raise SystemExit(f"{wrong} certified results disagree with manifold3d")
    if not checked:
        raise SystemExit("no certified result was compared with manifold3d")


if __name__ == "__main__":
    main()
