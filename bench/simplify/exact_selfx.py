"""Exact confirmation of self-intersection candidates (rational arithmetic,
independent of tp's own test): two triangles of a mesh intersect when
their intersection holds a point outside the vertices and edge they
share. Each edge of one triangle is cut with the other exactly; the
candidates come from pymeshlab's per-face test, which works in floating
point and flags nearly coplanar neighbours."""
from fractions import Fraction as Q
from itertools import combinations

import numpy as np


def _sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _on_closed_segment(x, a, b):
    d = _sub(b, a)
    if _cross(_sub(x, a), d) != (0, 0, 0):
        return False
    t = _dot(_sub(x, a), d)
    return 0 <= t <= _dot(d, d)


def _segment_triangle(p, q, t):
    """The intersection of segment pq with the closed triangle t, as a list
    of points (empty, one point, or the two ends of a sub-segment)."""
    a, b, c = t
    n = _cross(_sub(b, a), _sub(c, a))
    if n == (0, 0, 0):
        return []
    sp, sq = _dot(n, _sub(p, a)), _dot(n, _sub(q, a))
    # Project along the normal's largest component.
    k = max(range(3), key=lambda i: abs(n[i]))
    u, v = (k + 1) % 3, (k + 2) % 3

    def o2(x, y, z):
        return (y[u] - x[u]) * (z[v] - x[v]) - (y[v] - x[v]) * (z[u] - x[u])

    orient = 1 if o2(a, b, c) > 0 else -1

    def inside(x):
        return all(orient * o2(e0, e1, x) >= 0 for e0, e1 in ((a, b), (b, c), (c, a)))

    if sp == 0 and sq == 0:
        # Coplanar: clip the segment by the triangle's three half-planes.
        t0, t1 = Q(0), Q(1)
        d = _sub(q, p)
        for e0, e1 in ((a, b), (b, c), (c, a)):
            # orient * o2(e0, e1, p + s d) >= 0, linear in s.
            f0 = orient * o2(e0, e1, p)
            f1 = orient * o2(e0, e1, q) - f0
            if f1 == 0:
                if f0 < 0:
                    return []
                continue
            s = Q(-f0) / f1
            if f1 > 0:
                t0 = max(t0, s)
            else:
                t1 = min(t1, s)
            if t0 > t1:
                return []
        pt = lambda s: tuple(p[i] + s * d[i] for i in range(3))  # noqa: E731
        return [pt(t0)] if t0 == t1 else [pt(t0), pt(t1)]
    if (sp > 0 and sq > 0) or (sp < 0 and sq < 0):
        return []
    s = Q(sp) / (sp - sq)
    x = tuple(p[i] + s * (q[i] - p[i]) for i in range(3))
    return [x] if inside(x) else []


def triangles_intersect(t1, t2, shared):
    """Whether triangles t1, t2 (rational corner triples) meet outside the
    shared corners `shared` (a list of corners, 0 to 2 of them)."""
    def allowed(x):
        if len(shared) == 2:
            return _on_closed_segment(x, shared[0], shared[1])
        return x in shared

    for s, t in ((t1, t2), (t2, t1)):
        for i in range(3):
            p, q = s[i], s[(i + 1) % 3]
            if p in shared and q in shared:
                continue  # the shared edge
            hit = _segment_triangle(p, q, t)
            if len(hit) == 2 or (len(hit) == 1 and not allowed(hit[0])):
                return True
    return False


def confirmed_faces(V, F, candidates):
    """The faces among `candidates` that exactly intersect another
    candidate face (pymeshlab flags both faces of a pair)."""
    R = {}

    def corner(i):
        if i not in R:
            R[i] = tuple(Q(float(c)) for c in V[i])
        return R[i]

    lo = {f: V[F[f]].min(0) for f in candidates}
    hi = {f: V[F[f]].max(0) for f in candidates}
    bad = set()
    for f, g in combinations(candidates, 2):
        if np.any(lo[f] > hi[g]) or np.any(lo[g] > hi[f]):
            continue
        t1 = tuple(corner(i) for i in F[f])
        t2 = tuple(corner(i) for i in F[g])
        shared = [corner(i) for i in set(F[f].tolist()) & set(F[g].tolist())]
        if triangles_intersect(t1, t2, shared):
            bad.update((f, g))
    return len(bad)
