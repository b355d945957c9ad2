#!/usr/bin/env python3
"""Byte-identity of tp's outputs across a change (issue 18's check).

Runs one `tp` binary on a fixed set of cases and stores every output mesh
and every JSON report (with the wall-clock `seconds` keys removed) in a
folder; `diff` compares two such folders file by file. Record with the old
binary, change the code, record with the new one, diff:

    cargo build --release -p tp-cli          # at the old commit
    python3 bench/identity/identity.py record /tmp/id-old --tp OLD/tp
    python3 bench/identity/identity.py record /tmp/id-new --tp target/release/tp
    python3 bench/identity/identity.py diff /tmp/id-old /tmp/id-new

Cases: `tp extract` on every closed corpus model at eps-rel 1/64 and
1/128, `tp boolean` on the pairs of bench/boolean/compare.py (each model
with its copy turned 30 degrees about (1,1,0) around its centroid and
moved 0.2 of its diagonal along x; written here with the standard library
only, so the inputs are not numpy's but are the same for both binaries),
`tp csg` on a scene of primitives and a mesh, `tp demo`, `tp sdf` and
`tp mc` on fixed inputs, `tp info --json`, and the writers (OBJ, STL, PLY,
GLB). Standard library only. Exit status 1 when `diff` finds a difference.
Reports are compared with the record's folder name and wall-clock times
(`0.24 s`) masked; everything else, meshes included, byte for byte.

Env: TP_MODELS (../shared/models), MODELS (comma list, default: every
closed model of inventory.json), PAIRS (eight,fertility,armadillo-igl).
"""
import hashlib, json, math, os, re, subprocess, sys

HERE = os.path.dirname(os.path.abspath(__file__))
MODELS_DIR = os.environ.get("TP_MODELS", os.path.join(HERE, "../../../shared/models"))
PAIRS = os.environ.get("PAIRS", "eight,fertility,armadillo-igl").split(",")


def closed_models():
    inv = json.load(open(os.path.join(MODELS_DIR, "inventory.json")))
    if os.environ.get("MODELS"):
        return os.environ["MODELS"].split(",")
    return sorted(
        n
        for n, f in inv.items()
        if f["watertight"] and f["winding_consistent"] and f["nonmanifold_edges"] == 0
    )


def read_obj(path):
    V, F = [], []
    for line in open(path):
        p = line.split()
        if not p:
            continue
        if p[0] == "v":
            V.append([float(x) for x in p[1:4]])
        elif p[0] == "f":
            F.append([int(x.split("/")[0]) - 1 for x in p[1:4]])
    return V, F


def second_copy(V):
    """compare.py's second operand: turned 30 degrees about (1,1,0) around
    the centroid, moved 0.2 of the diagonal along x."""
    n = len(V)
    c = [sum(v[i] for v in V) / n for i in range(3)]
    lo = [min(v[i] for v in V) for i in range(3)]
    hi = [max(v[i] for v in V) for i in range(3)]
    d = math.sqrt(sum((hi[i] - lo[i]) ** 2 for i in range(3)))
    ax = [1 / math.sqrt(2), 1 / math.sqrt(2), 0.0]
    a = math.radians(30)
    K = [[0, -ax[2], ax[1]], [ax[2], 0, -ax[0]], [-ax[1], ax[0], 0]]
    KK = [[sum(K[i][k] * K[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
    R = [
        [(i == j) + math.sin(a) * K[i][j] + (1 - math.cos(a)) * KK[i][j] for j in range(3)]
        for i in range(3)
    ]
    out = []
    for v in V:
        q = [v[i] - c[i] for i in range(3)]
        r = [sum(R[i][j] * q[j] for j in range(3)) + c[i] for i in range(3)]
        r[0] += 0.2 * d
        out.append(r)
    return out


def write_obj(path, V, F):
    with open(path, "w") as f:
        for v in V:
            f.write("v %r %r %r\n" % tuple(v))
        for t in F:
            f.write("f %d %d %d\n" % (t[0] + 1, t[1] + 1, t[2] + 1))


def strip_seconds(x):
    if isinstance(x, dict):
        return {k: strip_seconds(v) for k, v in x.items() if k != "seconds"}
    if isinstance(x, list):
        return [strip_seconds(v) for v in x]
    return x


def run(tp, args, out, name, allowed=(0, 3)):
    """Runs `tp ARGS`; stores stdout (JSON objects, one per line, without
    `seconds`, or the text) and the exit code as OUT/NAME.out."""
    p = subprocess.run([tp] + args, capture_output=True, text=True)
    if p.returncode not in allowed:
        sys.exit(f"tp {' '.join(args)}: exit {p.returncode}\n{p.stderr}")
    lines = []
    for line in p.stdout.splitlines():
        try:
            lines.append(json.dumps(strip_seconds(json.loads(line)), sort_keys=True))
        except ValueError:
            lines.append(line)
    with open(os.path.join(out, name + ".out"), "w") as f:
        f.write(f"exit {p.returncode}\n" + "\n".join(lines) + "\n")
    print(f"  {name}: exit {p.returncode}", flush=True)


SCENE = {
    "difference": [
        {"union": [{"box": {"size": [2, 1.4, 0.6]}}, {"transform": {
            "translate": [0.9, 0.2, 0.3], "node": {"sphere": {"radius": 0.45}}}}]},
        {"transform": {"rotate": {"axis": [1, 0, 0], "degrees": 20},
                       "node": {"cylinder": {"radius": 0.25, "height": 3}}}},
        {"transform": {"translate": [-0.6, 0, 0.3], "scale": 0.25,
                       "node": {"mesh": {"path": "torus.obj"}}}},
    ]
}


def record(out, tp):
    os.makedirs(out, exist_ok=True)
    inputs = os.path.join(out, "inputs")
    os.makedirs(inputs, exist_ok=True)
    model = lambda n: os.path.join(MODELS_DIR, n + ".obj")  # noqa: E731
    o = lambda n: os.path.join(out, n)  # noqa: E731
    print("extract (corpus, 1/64 and 1/128)", flush=True)
    for name in closed_models():
        for r in (64, 128):
            case = f"extract-{name}-{r}"
            run(tp, ["extract", model(name), "--eps-rel", f"1/{r}", "-o", o(case + ".obj"),
                     "--json"], out, case)
    print("boolean (compare.py pairs, 1/64)", flush=True)
    for name in PAIRS:
        V, F = read_obj(model(name))
        b = os.path.join(inputs, name + "-b.obj")
        write_obj(b, second_copy(V), F)
        for op in ("union", "difference", "intersection"):
            case = f"boolean-{name}-{op}"
            run(tp, ["boolean", model(name), b, "--op", op, "--eps-rel", "1/64", "-o",
                     o(case + ".obj"), "--json"], out, case)
    print("csg, writers, demo, sdf, mc, info", flush=True)
    scene = os.path.join(inputs, "scene.json")
    json.dump(SCENE, open(scene, "w"))
    os.symlink(model("torus"), os.path.join(inputs, "torus.obj")) if not os.path.exists(
        os.path.join(inputs, "torus.obj")) else None
    run(tp, ["csg", scene, "--eps-rel", "1/100", "-o", o("csg.obj"), "--json"], out, "csg")
    for ext in ("obj", "stl", "ply", "glb"):
        run(tp, ["extract", "@genus3", "--eps-rel", "1/50", "-o", o("writer." + ext), "--json"],
            out, "writer-" + ext)
    run(tp, ["extract", scene, "--uniform", "64", "-o", o("uniform.obj"), "--json"], out,
        "uniform")
    run(tp, ["demo", "-o", o("demo")], out, "demo")
    run(tp, ["sdf", model("fertility"), "--res", "64", "-o", o("sdf-fertility.npy")], out,
        "sdf-fertility")
    run(tp, ["sdf", model("kitten"), "--res", "48", "-o", o("sdf-kitten.npy")], out,
        "sdf-kitten")
    run(tp, ["mc", o("sdf-fertility.npy"), "-o", o("mc-fertility.obj")], out, "mc-fertility")
    run(tp, ["mc", o("sdf-kitten.npy"), "-o", o("mc-kitten.ply")], out, "mc-kitten")
    run(tp, ["info", "--json", model("tray-bottom"), model("chair"), model("kitten"),
             "@torus", "@genus3"], out, "info-json")
    run(tp, ["info", model("tray-bottom"), model("chair"), "@torus"], out, "info-text")


TIMING = re.compile(r"\b\d+(\.\d+)? s\b")


def digest(path, top):
    """The file's hash; for the stored outputs, after replacing the record's
    own folder by OUT and wall-clock times (`0.24 s`) by `T s`."""
    data = open(path, "rb").read()
    if path.endswith(".out"):
        text = data.decode().replace(os.path.abspath(top), "OUT")
        data = TIMING.sub("T s", text).encode()
    return hashlib.sha256(data).hexdigest()


def files(top):
    for d, _, names in os.walk(top):
        for n in names:
            p = os.path.join(d, n)
            if not os.path.islink(p):
                yield os.path.relpath(p, top)


def diff(a, b):
    fa, fb = set(files(a)), set(files(b))
    bad = sorted(fa ^ fb)
    for n in bad:
        print(f"only in {'old' if n in fa else 'new'}: {n}")
    same = 0
    for n in sorted(fa & fb):
        if digest(os.path.join(a, n), a) == digest(os.path.join(b, n), b):
            same += 1
        else:
            print(f"differs: {n}")
            bad.append(n)
    print(f"{same} identical, {len(bad)} different or missing")
    return 1 if bad else 0


if __name__ == "__main__":
    if len(sys.argv) >= 3 and sys.argv[1] == "record":
        tp = "target/release/tp"
        if "--tp" in sys.argv:
            tp = sys.argv[sys.argv.index("--tp") + 1]
        record(sys.argv[2], os.path.abspath(tp))
    elif len(sys.argv) == 4 and sys.argv[1] == "diff":
        sys.exit(diff(sys.argv[2], sys.argv[3]))
    else:
        sys.exit(__doc__)
