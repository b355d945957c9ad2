#!/usr/bin/env python3
"""Side-by-side Marching Cubes throughput: tp vs scikit-image and PyMCubes.

Same inputs as ../shared/peers/bench_mc.py: the analytic torus and union of spheres of
../shared/peers/common.py sampled (float32) on n^3 points of [-1, 1]^3, n = 128, 256, 512.
Grids are computed once and cached as .npy files; every timing covers the extraction call
only (sampling and file reading excluded). The peers are single-threaded; tp runs with 1 and
2 threads. Medians of REPEATS runs, all in one session.

Usage (from the workspace root):
    bash /work/shared/peers/setup.sh                      # once: venv in /tmp/tp-peers
    /tmp/tp-peers/venv/bin/python bench/mc/compare.py    # or: bench/mc/compare.sh
Env: REPEATS=5 SIZES=128,256,512 PEERS=/work/shared/peers GRIDS=/tmp/tp-mc-grids
Writes bench/mc/results.json and prints a Markdown table.
"""
import json, os, platform, statistics, subprocess, sys, time, gc

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
PEERS = os.environ.get("PEERS", os.path.abspath(os.path.join(ROOT, "..", "shared", "peers")))
sys.path.insert(0, PEERS)

import numpy as np  # noqa: E402
import skimage.measure as skm  # noqa: E402
import mcubes  # noqa: E402
from common import grid_cube, torus_sdf_np, spheres_sdf_np, topology  # noqa: E402

SIZES = [int(s) for s in os.environ.get("SIZES", "128,256,512").split(",")]
REPEATS = int(os.environ.get("REPEATS", "5"))
GRIDS = os.environ.get("GRIDS", "/tmp/tp-mc-grids")
FIELDS = [("torus", torus_sdf_np), ("spheres", spheres_sdf_np)]


def load1():
    return float(open("/proc/loadavg").read().split()[0])


def median_time(fn):
    ts = []
    out = None
    for _ in range(REPEATS):
        out = None
        gc.collect()
        t = time.perf_counter()
        out = fn()
        ts.append(time.perf_counter() - t)
    return statistics.median(ts), ts, out


def grid_path(label, n):
    return os.path.join(GRIDS, f"{label}_{n}.npy")


def make_grids():
    """Same values as common.grid_cube + the common.py SDFs (elementwise, so computing one
    x-slab at a time gives identical float32 samples), without the 3 x n^3 float64 meshgrid."""
    os.makedirs(GRIDS, exist_ok=True)
    for n in SIZES:
        for label, f in FIELDS:
            p = grid_path(label, n)
            if os.path.exists(p):
                continue
            ax = np.linspace(-1.0, 1.0, n)
            Y, Z = np.meshgrid(ax, ax, indexing="ij")
            vol = np.empty((n, n, n), np.float32)
            for i in range(n):
                vol[i] = f(np.full_like(Y, ax[i]), Y, Z).astype(np.float32)
            np.save(p, vol)
            del vol
            gc.collect()


def build_tp():
    subprocess.run(["cargo", "build", "--release", "-q", "-p", "tp-mc", "--example", "time_npy"],
                   cwd=ROOT, check=True)
    return os.path.join(ROOT, "target", "release", "examples", "time_npy")


def main():
    make_grids()
    exe = build_tp()
    rows = []
    for n in SIZES:
        for label, _ in FIELDS:
            path = grid_path(label, n)
            vol32 = np.load(path)
            vol64 = vol32.astype(np.float64)
            nvox = vol32.size
            for meth, fn in [
                ("skimage lewiner f32", lambda: skm.marching_cubes(vol32, 0.0, method="lewiner")),
                ("skimage lorensen f32", lambda: skm.marching_cubes(vol32, 0.0, method="lorensen")),
                ("pymcubes f64", lambda: mcubes.marching_cubes(vol64, 0.0)),
            ]:
                l0 = load1()
                med, ts, out = median_time(fn)
                V, F = out[0], out[1]
                t = topology(V, F)
                rows.append(dict(field=label, n=n, method=meth, threads=1, median_s=med, runs=ts,
                                 mvox_per_s=nvox / med / 1e6, triangles=int(len(F)),
                                 closed=t["closed"], euler=t["euler"], components=t["components"],
                                 load1_before=l0, load1_after=load1()))
                print(f"{label:8s} {n:4d} {meth:22s} {med:8.4f}s {nvox / med / 1e6:8.1f} Mvox/s", flush=True)
                del out, V, F
            del vol32, vol64
            gc.collect()
            l0 = load1()
            res = subprocess.run([exe, "--repeats", str(REPEATS), "--threads", "1,2", path],
                                 check=True, capture_output=True, text=True).stdout
            for line in res.splitlines():
                r = json.loads(line)
                rows.append(dict(field=label, n=n, method="tp", threads=r["threads"],
                                 median_s=r["median_s"], runs=r["runs"], mvox_per_s=r["mvox_per_s"],
                                 triangles=r["triangles"], closed=r["closed"], manifold=r["manifold"],
                                 euler=r["euler"], components=r["components"], load1_before=l0,
                                 load1_after=load1()))
                print(f"{label:8s} {n:4d} {'tp ' + str(r['threads']) + 't':22s} {r['median_s']:8.4f}s "
                      f"{r['mvox_per_s']:8.1f} Mvox/s closed={r['closed']} manifold={r['manifold']}", flush=True)
    cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
    env = dict(cpu=cpu, nproc=os.cpu_count(), python=platform.python_version(),
               numpy=np.__version__, skimage=__import__("skimage").__version__, repeats=REPEATS)
    json.dump(dict(env=env, rows=rows), open(os.path.join(HERE, "results.json"), "w"), indent=1)

    def find(field, n, method, threads=1):
        return next(r for r in rows if (r["field"], r["n"], r["method"], r["threads"]) == (field, n, method, threads))

    print(f"\nMachine: {cpu}, {os.cpu_count()} cores; medians of {REPEATS} runs; Mvox/s = n^3 / time\n")
    print("| grid | n | skimage lewiner | skimage lorensen | pymcubes | tp 1 thread | tp 2 threads "
          "| tp1 / lewiner | tp2 / lewiner | tp1 / pymcubes | triangles (tp = pymcubes) | tp closed+manifold "
          "| load1 (peers / tp) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for n in SIZES:
        for label, _ in FIELDS:
            lw, lo, pm = (find(label, n, m) for m in ("skimage lewiner f32", "skimage lorensen f32", "pymcubes f64"))
            t1, t2 = find(label, n, "tp", 1), find(label, n, "tp", 2)
            print(f"| {label} | {n} | {lw['mvox_per_s']:.0f} | {lo['mvox_per_s']:.0f} | {pm['mvox_per_s']:.0f} "
                  f"| {t1['mvox_per_s']:.0f} | {t2['mvox_per_s']:.0f} "
                  f"| {lw['median_s'] / t1['median_s']:.2f}x | {lw['median_s'] / t2['median_s']:.2f}x "
                  f"| {pm['median_s'] / t1['median_s']:.2f}x "
                  f"| {t1['triangles']:,} {'=' if t1['triangles'] == pm['triangles'] else '!='} {pm['triangles']:,} "
                  f"| {t1['closed'] and t1['manifold']} "
                  f"| {max(r['load1_before'] for r in (lw, lo, pm)):.1f} / {t1['load1_before']:.1f} |")


if __name__ == "__main__":
    main()
