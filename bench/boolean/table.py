#!/usr/bin/env python3
"""The table of issue 23 (touching and coincident primitives), timed for
one or more `tp` binaries in alternation, in one run.

Rows: unit cubes sharing a face, an edge, a corner (unions); a cylinder
minus a narrower one of the same height (a tube); a cube minus two cubes
moved diagonally, all of one height (two posts); and each turned off the
axes as a whole. For every binary: wall time, certified or not, the
uncertified cells, components and genus of the output.

Usage: python3 bench/boolean/table.py BIN [BIN ...]   (RUNS=2, EPS=1/128)
"""
import json, os, subprocess, sys, tempfile, time

BOX = {"box": {"size": [1, 1, 1]}}


def moved(t, node=BOX):
    return {"transform": {"translate": t, "node": node}}


def cyl(r):
    return {"cylinder": {"radius": r, "height": 1}}


ROWS = {
    "cube on cube": {"union": [BOX, moved([1, 0, 0])]},
    "cubes along an edge": {"union": [BOX, moved([1, 1, 0])]},
    "cubes at a corner": {"union": [BOX, moved([1, 1, 1])]},
    "tube": {"difference": [cyl(1.0), cyl(0.8)]},
    "two posts": {"difference": [{"difference": [BOX, moved([0.3, 0.3, 0])]}, moved([-0.3, -0.3, 0])]},
}


def turned(node):
    return {"transform": {"rotate": {"axis": [1, 2, 3], "degrees": 37}, "node": node}}


def main():
    bins = sys.argv[1:] or ["target/release/tp"]
    runs = int(os.environ.get("RUNS", "2"))
    eps = os.environ.get("EPS", "1/128")
    tmp = tempfile.mkdtemp(prefix="tp-table-")
    scenes = []
    for name, node in ROWS.items():
        for tag, n in (("", node), (" (turned)", turned(node))):
            path = os.path.join(tmp, f"{len(scenes)}.json")
            with open(path, "w") as f:
                json.dump(n, f)
            scenes.append((name + tag, path))
    best = {}
    for _ in range(runs):
        for name, path in scenes:
            for b in bins:
                t = time.perf_counter()
                p = subprocess.run([b, "csg", path, "-o", path + ".obj", "--eps-rel", eps, "--json"],
                                   capture_output=True, text=True)
                wall = time.perf_counter() - t
                r = json.loads(p.stdout)
                key = (name, b)
                row = (wall, r["certified"], r["uncertified_cells"], r["mesh"]["components"], r["mesh"]["genus"])
                if key not in best or wall < best[key][0]:
                    best[key] = row
    print(f"{'case':28} {'binary':24} {'wall s':>7} {'cert':>5} {'uncertified':>11} {'comps':>5} {'genus':>5}")
    for name, _ in scenes:
        for b in bins:
            wall, cert, unc, comps, genus = best[(name, b)]
            print(f"{name:28} {b[-24:]:24} {wall:7.2f} {str(cert):>5} {unc:>11} {comps:>5} {str(genus):>5}")


if __name__ == "__main__":
    main()
