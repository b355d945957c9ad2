#!/usr/bin/env python3
"""Old and new binary alternated in one run (issue 18's speed check).

    python3 bench/identity/alternate.py OLD_TP NEW_TP [--runs N] -- ARGS...

Runs `OLD_TP ARGS` and `NEW_TP ARGS` alternately N times each (default 5),
after one warm-up run of each, and prints every run's wall time and, when
the command prints JSON with a `seconds` key (`--json`), that figure too;
then the medians and the new/old ratio. The machine is shared and noisy:
only ratios from one alternated run mean anything. Standard library only.
"""
import json, statistics, subprocess, sys, time


def one(cmd):
    t = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t
    if p.returncode not in (0, 3):
        sys.exit(f"{' '.join(cmd)}: exit {p.returncode}\n{p.stderr}")
    seconds = None
    for line in p.stdout.splitlines():
        try:
            seconds = json.loads(line).get("seconds", seconds)
        except (ValueError, AttributeError):
            pass
    return wall, seconds


def main():
    argv = sys.argv[1:]
    if "--" not in argv or len(argv[: argv.index("--")]) < 2:
        sys.exit(__doc__)
    head, args = argv[: argv.index("--")], argv[argv.index("--") + 1 :]
    runs = 5
    if "--runs" in head:
        runs = int(head[head.index("--runs") + 1])
    old, new = head[0], head[1]
    for tp in (old, new):
        one([tp] + args)
    res = {old: [], new: []}
    for i in range(runs):
        for tp in (old, new):
            wall, secs = one([tp] + args)
            res[tp].append((wall, secs))
            tag = "old" if tp == old else "new"
            extra = f", seconds {secs:.3f}" if secs is not None else ""
            print(f"run {i + 1} {tag}: wall {wall:.3f} s{extra}", flush=True)
    for key, idx in (("wall", 0), ("seconds", 1)):
        o = [r[idx] for r in res[old] if r[idx] is not None]
        n = [r[idx] for r in res[new] if r[idx] is not None]
        if o and n:
            mo, mn = statistics.median(o), statistics.median(n)
            print(f"{key}: old median {mo:.3f} s ({min(o):.3f}-{max(o):.3f}), "
                  f"new median {mn:.3f} s ({min(n):.3f}-{max(n):.3f}), new/old {mn / mo:.3f}")


if __name__ == "__main__":
    main()
