#!/usr/bin/env python3
"""tp sdf against libigl's signed_distance on the same grid, in one run.

For each mesh, `tp sdf --res N` picks the grid (cubic voxels, N samples on the
longest axis of the 5%-padded box) and writes it with its sidecar; this script
rebuilds exactly those points, times libigl's signed_distance with the
pseudonormal and the fast-winding-number sign on them, times tp in the same
two sign modes and in its default `auto` (compared with libigl's
pseudonormal) (BVH build + sampling, as reported by tp itself; file writing excluded,
as libigl's arrays stay in memory), checks that the values agree, and prints
the ratios of queries per second.

Usage (from the repository root, after `cargo build --release -p tp-cli`):
    bash ../shared/peers/setup.sh
    /tmp/tp-peers/venv/bin/python bench/sdf/compare.py [mesh ...]
Env: TP_MODELS (default ../shared/models), N (default 128), REPEATS (default 3),
     TP (default target/release/tp).
"""
import json, os, statistics, subprocess, sys, tempfile, time

import numpy as np
import igl

MODELS = os.environ.get("TP_MODELS", os.path.join(os.path.dirname(__file__), "../../../shared/models"))
N = int(os.environ.get("N", "128"))
REPEATS = int(os.environ.get("REPEATS", "3"))
TP = os.environ.get("TP", "target/release/tp")
T = igl.SignedDistanceType


def load_obj(path):
    V, F = [], []
    with open(path) as f:
        for line in f:
            if line.startswith("v "):
                V.append([float(x) for x in line.split()[1:4]])
            elif line.startswith("f "):
                idx = [int(w.split("/")[0]) - 1 for w in line.split()[1:]]
                for k in range(1, len(idx) - 1):
                    F.append([idx[0], idx[k], idx[k + 1]])
    return np.array(V, float), np.array(F, np.int64)


def run_tp(mesh, out, sign):
    cmd = [TP, "sdf", mesh, "--res", str(N), "--sign", sign, "--dtype", "f64", "-o", out, "--json"]
    runs = []
    for _ in range(REPEATS):
        r = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
        runs.append(r["build_seconds"] + r["sample_seconds"])
    return statistics.median(runs), r


def median_time(fn):
    ts, out = [], None
    for _ in range(REPEATS):
        t = time.perf_counter()
        out = fn()
        ts.append(time.perf_counter() - t)
    return statistics.median(ts), out


def main():
    names = sys.argv[1:] or ["armadillo-igl", "igea", "dragon-res2"]
    tmp = tempfile.mkdtemp(prefix="tp-sdf-bench-")
    print(f"grid N={N}, repeats={REPEATS}, load {os.getloadavg()[0]:.2f}")
    print(f"{'mesh':14s} {'sign':14s} {'queries':>9s} {'tp q/s':>11s} {'igl q/s':>11s} {'ratio':>6s} {'max |d-igl|':>11s} {'sign agree':>10s}")
    for name in names:
        path = os.path.join(MODELS, name + ".obj")
        V, F = load_obj(path)
        exact = None
        igl_runs = {}
        # Same sign mode on both sides (tp's pseudonormal is, like libigl's,
        # wrong on meshes that are not closed manifolds), plus tp's default
        # `auto`, which picks the winding number for those.
        for tp_sign, igl_sign, label in [("pseudonormal", T.SIGNED_DISTANCE_TYPE_PSEUDONORMAL, "pseudonormal"),
                                        ("auto", T.SIGNED_DISTANCE_TYPE_PSEUDONORMAL, "auto"),
                                        ("winding", T.SIGNED_DISTANCE_TYPE_FAST_WINDING_NUMBER, "winding")]:
            out = os.path.join(tmp, f"{name}-{tp_sign}.npy")
            t_tp, info = run_tp(path, out, tp_sign)
            grid = np.load(out)
            nz, ny, nx = grid.shape
            h, o = info["spacing"], np.array(info["origin"])
            z, y, x = np.meshgrid(np.arange(nz), np.arange(ny), np.arange(nx), indexing="ij")
            P = np.stack([o[0] + h * x.ravel(), o[1] + h * y.ravel(), o[2] + h * z.ravel()], 1)
            if igl_sign not in igl_runs:
                igl_runs[igl_sign] = median_time(lambda: igl.signed_distance(P, V, F, igl_sign)[0])
            t_igl, S = igl_runs[igl_sign]
            if exact is None:
                # libigl's exact unsigned distance: the magnitude to agree with
                # (its fast-winding mode reports approximate magnitudes).
                exact = igl.signed_distance(P, V, F, T.SIGNED_DISTANCE_TYPE_UNSIGNED)[0]
            ours = grid.ravel()
            diff = np.abs(np.abs(ours) - exact).max()
            near = np.abs(S) > 1e-9 * np.abs(S).max()
            agree = np.mean(np.sign(ours[near]) == np.sign(S[near]))
            q = len(P)
            if label == "auto":
                label = "auto=" + ("pn" if info["sign"] == "pseudonormal" else "wn")
            print(f"{name:14s} {label:14s} {q:9d} {q / t_tp:11.0f} {q / t_igl:11.0f} {t_igl / t_tp:6.2f} {diff:11.2e} {agree:10.6f}",
                  flush=True)


if __name__ == "__main__":
    main()
