#!/usr/bin/env python3
"""tp's certified Minkowski sums with a ball against manifold3d's
`minkowski_sum` (issue 19), both in one run.

Rows:
- frame: cube(10, centred) - sphere(6) (manifold3d's own mesh of it, the
  sphere with FRAME_SEGMENTS segments: a frame of genus 5) plus a ball of radius 1;
  manifold3d sums it with its sphere(1) mesh of SEGMENTS segments, tp with
  the ball itself (`tp minkowski frame.obj ball.json`), at the eps-rel
  EPS and, when FINE=1, at an absolute eps that makes tp's certified
  bound at most manifold3d's faceting error (how far inside the ball its
  sphere mesh reaches).
- frame plus a cube of side 2 turned 30 degrees about (1, 1, 1): a convex
  polytope tool, exact on both sides (tp's `tp minkowski frame.obj
  cube.obj`), so the outputs differ by at most tp's bound.
- frame plus a cross of two cylinders (CROSS_SEGMENTS sides, radius 0.5,
  length 3) turned 30 degrees about (1, 1, 1): both operands not convex
  (manifold3d sums their union, tp takes the cylinders as the two convex
  parts of one tool mesh), exact on both sides.
- armadillo-igl plus a ball of 2% of its diagonal (tp at EPS; manifold3d
  under a TIMEOUT).

Both sides' wall time and peak memory (tp: the process; manifold3d: the
peak resident size of the worker process), tp's certificate, both
outputs' components and genus, and the two-sided Hausdorff distance
between the outputs (sampled, libigl) when both finished.

Exits non-zero if a certified tp result has other components or genus
than manifold3d's, or if nothing was compared.

Usage (from the repository root, after `cargo build --release -p tp-cli`):
    bash ../shared/peers/setup.sh
    /tmp/tp-peers/venv/bin/python bench/minkowski/compare.py [row ...]
Env: TP (target/release/tp), EPS (128), SEGMENTS (16), FINE (0),
     TIMEOUT (600 s), SAMPLES (2000), ROWS (frame,cube,cross,armadillo),
     CROSS_SEGMENTS (32), FRAME_SEGMENTS (48: the frame's sphere).
"""
import json, multiprocessing as mp, os, resource, subprocess, sys, tempfile, time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "boolean"))
import compare  # noqa: E402  (write_obj, hausdorff, to_vf, manifold_of, load, topology)
from common import load, topology  # noqa: E402

import numpy as np  # noqa: E402
import manifold3d as m3  # noqa: E402
import trimesh  # noqa: E402

TP = os.environ.get("TP", "target/release/tp")
EPS = int(os.environ.get("EPS", "128"))
SEGMENTS = int(os.environ.get("SEGMENTS", "16"))
FINE = os.environ.get("FINE", "0") == "1"
TIMEOUT = float(os.environ.get("TIMEOUT", "600"))
ROWS = os.environ.get("ROWS", "frame,cube,cross,armadillo").split(",")
CROSS_SEGMENTS = int(os.environ.get("CROSS_SEGMENTS", "32"))
FRAME_SEGMENTS = int(os.environ.get("FRAME_SEGMENTS", "48"))


def tool_manifold(tool):
    kind, size = tool
    if kind == "ball":
        return m3.Manifold.sphere(size, SEGMENTS)
    if kind == "cross":
        parts = [compare.manifold_of(V, F) for V, F in cross_parts(size)]
        return parts[0] + parts[1]
    V, F = cube_tool(size)
    return compare.manifold_of(V, F)


def cross_parts(length):
    """A tool that is not convex: two cylinders of radius 0.5 and `length`
    (CROSS_SEGMENTS sides) crossing at right angles through the origin,
    turned 30 degrees about (1, 1, 1). manifold3d gets their union, tp
    the two as components of one mesh (a tool of two convex parts)."""
    R = compare.rot_matrix([1, 1, 1], 30)
    along_z = m3.Manifold.cylinder(length, 0.5, 0.5, CROSS_SEGMENTS, True)
    along_x = along_z.rotate([0, 90, 0])
    out = []
    for m in (along_z, along_x):
        V, F = compare.to_vf(m)
        out.append((V @ R.T, F))
    return out


def cube_tool(side):
    """A cube of `side` centred at the origin, turned 30 degrees about (1, 1, 1)."""
    m = m3.Manifold.cube([side, side, side], True)
    V, F = compare.to_vf(m)
    return V @ compare.rot_matrix([1, 1, 1], 30).T, F


def m3_sum(V, F, tool, out_path, queue):
    """In a worker: manifold3d's sum of (V, F) with the tool's mesh, timed;
    the result written to out_path."""
    A = compare.manifold_of(V, F)
    B = tool_manifold(tool)
    t = time.perf_counter()
    R = A.minkowski_sum(B)
    RV, RF = compare.to_vf(R)
    seconds = time.perf_counter() - t
    compare.write_obj(out_path, RV, RF)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    queue.put(dict(seconds=seconds, peak_mb=peak, triangles=int(len(RF)), b_triangles=int(B.num_tri())))


def faceting_error(radius):
    """How far inside the ball manifold3d's sphere mesh reaches: for each
    of its triangles, the radius less the distance of its plane from the
    centre (at least the deviation of the triangle, whose vertices are on
    the sphere)."""
    SV, SF = compare.to_vf(m3.Manifold.sphere(radius, SEGMENTS))
    a, b, c = SV[SF[:, 0]], SV[SF[:, 1]], SV[SF[:, 2]]
    n = np.cross(b - a, c - a)
    n /= np.linalg.norm(n, axis=1)[:, None]
    return float(radius - np.abs(np.einsum("ij,ij->i", n, a)).min())


def run_m3(V, F, tool, out_path):
    q = mp.Queue()
    p = mp.Process(target=m3_sum, args=(V, F, tool, out_path, q))
    p.start()
    p.join(TIMEOUT)
    if p.is_alive():
        p.kill()
        p.join()
        return None
    return q.get() if not q.empty() else None


def run_tp(a, ball, eps_args, out_path):
    cmd = ["/usr/bin/time", "-f", "%M", TP, "minkowski", a, ball, *eps_args, "-o", out_path, "--json"]
    t = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t
    if p.returncode not in (0, 3):
        raise SystemExit(f"tp failed ({p.returncode}): {p.stderr}")
    peak = float(p.stderr.strip().splitlines()[-1]) / 1024.0
    return wall, peak, json.loads(p.stdout)


def read_obj(path):
    """An OBJ as written by tp or `compare.write_obj`, through trimesh (as
    the Boolean comparison reads tp's outputs), vertices kept as they are."""
    tm = trimesh.load(path, force="mesh", process=False)
    return np.asarray(tm.vertices, float), np.asarray(tm.faces, np.int64)


def main():
    rows_wanted = sys.argv[1:] or ROWS
    tmp = tempfile.mkdtemp(prefix="tp-mink-")
    rng = np.random.default_rng(3)
    cases = []
    if "frame" in rows_wanted:
        frame = m3.Manifold.cube([10, 10, 10], True) - m3.Manifold.sphere(6, FRAME_SEGMENTS)
        V, F = compare.to_vf(frame)
        cases.append(("frame + ball(1)", V, F, ("ball", 1.0)))
    if "cube" in rows_wanted:
        frame = m3.Manifold.cube([10, 10, 10], True) - m3.Manifold.sphere(6, FRAME_SEGMENTS)
        V, F = compare.to_vf(frame)
        cases.append(("frame + cube(2)", V, F, ("cube", 2.0)))
    if "cross" in rows_wanted:
        frame = m3.Manifold.cube([10, 10, 10], True) - m3.Manifold.sphere(6, FRAME_SEGMENTS)
        V, F = compare.to_vf(frame)
        cases.append(("frame + cross(3)", V, F, ("cross", 3.0)))
    if "armadillo" in rows_wanted:
        V, F = load("armadillo-igl")
        cases.append(("armadillo + ball(2%)", V, F, ("ball", 0.02 * float(np.linalg.norm(V.max(0) - V.min(0))))))
    rows, wrong = [], 0
    for name, V, F, tool in cases:
        a = os.path.join(tmp, "a.obj")
        compare.write_obj(a, V, F)
        if tool[0] == "ball":
            b = os.path.join(tmp, "ball.json")
            with open(b, "w") as f:
                json.dump({"sphere": {"radius": tool[1]}}, f)
        elif tool[0] == "cross":
            b = os.path.join(tmp, "tool.obj")
            (V1, F1), (V2, F2) = cross_parts(tool[1])
            compare.write_obj(b, np.vstack([V1, V2]), np.vstack([F1, F2 + len(V1)]))
        else:
            b = os.path.join(tmp, "tool.obj")
            compare.write_obj(b, *cube_tool(tool[1]))
        m3_out = os.path.join(tmp, "m3.obj")
        m3r = run_m3(V, F, tool, m3_out)
        ref = None
        if m3r is not None:
            RV, RF = read_obj(m3_out)
            ref = topology(RV, RF, merge=False)
        facet = faceting_error(tool[1]) if tool[0] == "ball" else 0.0
        settings = [["--eps-rel", repr(1.0 / EPS)]]
        if FINE:
            # tp's bound is the diagonal of its finest certified cells.
            settings.append(["--eps", repr(facet / 3 ** 0.5)])
        for eps_args in settings:
            out = os.path.join(tmp, "tp.obj")
            wall, peak, rep = run_tp(a, b, eps_args, out)
            mesh = rep["mesh"]
            row = dict(case=name, triangles=int(len(F)), eps=" ".join(eps_args), tp_s=wall, tp_peak_mb=peak,
                       certified=rep["certified"], bound=rep["hausdorff_bound"], tp_triangles=mesh["triangles"],
                       tp_components=mesh["components"], tp_genus=mesh["genus"], facet_error=facet,
                       m3_s=None if m3r is None else m3r["seconds"],
                       m3_peak_mb=None if m3r is None else m3r["peak_mb"])
            if m3r is not None:
                row.update(m3_triangles=m3r["triangles"], m3_components=ref["components"], m3_genus=ref["genus"])
                TV, TF = read_obj(out)
                row["hausdorff"] = compare.hausdorff(TV, TF, RV, RF, rng)
                if rep["certified"]:
                    ok = mesh["components"] == ref["components"] and mesh["genus"] == ref["genus"]
                    # The peer's output is its faceted sum: within tp's bound
                    # plus that faceting error of the exact sum.
                    ok = ok and row["hausdorff"] <= rep["hausdorff_bound"] + facet
                    row["agrees"] = ok
                    wrong += 0 if ok else 1
            rows.append(row)
            print(json.dumps(row), flush=True)
    print()
    print(f"{'case':22} {'eps':18} {'m3 s':>8} {'tp s':>7} {'m3/tp':>7} {'cert':>5} {'bound':>7} {'facet':>6} "
          f"{'hausdorff':>9} {'genus tp/m3':>11} {'MB tp/m3':>12}")
    for r in rows:
        m3s = r["m3_s"]
        ratio = f"{m3s / r['tp_s']:7.1f}" if m3s else "      -"
        m3txt = f"{m3s:8.2f}" if m3s else f">{TIMEOUT:7.0f}"
        print(f"{r['case']:22} {r['eps']:18} {m3txt} {r['tp_s']:7.2f} {ratio} {str(r['certified']):>5} "
              f"{r['bound']:7.4f} {r['facet_error']:6.4f} {r.get('hausdorff', float('nan')):9.4f} "
              f"{str(r['tp_genus']) + '/' + str(r.get('m3_genus', '-')):>11} "
              f"{r['tp_peak_mb']:5.0f}/{(r['m3_peak_mb'] or float('nan')):<6.0f}")
    if wrong:
        raise SystemExit(f"{wrong} certified results disagree with manifold3d")
    if not any("agrees" in r for r in rows):
        raise SystemExit("no certified result was compared with manifold3d")
    print("every certified sum has manifold3d's components and genus, within tp's bound plus its faceting error")


if __name__ == "__main__":
    main()
