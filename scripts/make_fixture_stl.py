#!/usr/bin/env python3
"""Writes scenarios/meshes/fixture.stl: a U-shaped cradle (a part fixture), the polygon below
extruded by its height, as a closed ASCII STL with outward normals, in metres.

usage: scripts/make_fixture_stl.py [OUT]
"""
import sys

# Outline in the x-y plane, counter-clockwise [m]: a base bar with two posts.
POLY = [(-0.15, -0.08), (0.15, -0.08), (0.15, 0.08), (0.07, 0.08), (0.07, -0.02),
        (-0.07, -0.02), (-0.07, 0.08), (-0.15, 0.08)]
HEIGHT = 0.12


def cross(o, a, b):
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def inside(p, a, b, c):
    return cross(a, b, p) > 0 and cross(b, c, p) > 0 and cross(c, a, p) > 0


def ear_clip(poly):
    idx = list(range(len(poly)))
    tris = []
    while len(idx) > 3:
        for k in range(len(idx)):
            i, j, l = idx[k - 1], idx[k], idx[(k + 1) % len(idx)]
            a, b, c = poly[i], poly[j], poly[l]
            if cross(a, b, c) <= 0:
                continue
            if any(inside(poly[m], a, b, c) for m in idx if m not in (i, j, l)):
                continue
            tris.append((i, j, l))
            idx.pop(k)
            break
        else:
            raise SystemExit("polygon is not simple")
    tris.append(tuple(idx))
    return tris


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "scenarios/meshes/fixture.stl"
    n = len(POLY)
    lo = [(x, y, 0.0) for x, y in POLY]
    hi = [(x, y, HEIGHT) for x, y in POLY]
    faces = []
    for i, j, k in ear_clip(POLY):
        faces.append((hi[i], hi[j], hi[k]))  # top, normal +z
        faces.append((lo[i], lo[k], lo[j]))  # bottom, normal -z
    for i in range(n):
        j = (i + 1) % n
        faces.append((lo[i], lo[j], hi[j]))
        faces.append((lo[i], hi[j], hi[i]))
    lines = ["solid fixture"]
    for a, b, c in faces:
        u = [b[m] - a[m] for m in range(3)]
        v = [c[m] - a[m] for m in range(3)]
        nx, ny, nz = u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]
        norm = (nx * nx + ny * ny + nz * nz) ** 0.5
        lines.append(f"  facet normal {nx / norm:.6g} {ny / norm:.6g} {nz / norm:.6g}")
        lines.append("    outer loop")
        for p in (a, b, c):
            lines.append(f"      vertex {p[0]!r} {p[1]!r} {p[2]!r}")
        lines.append("    endloop")
        lines.append("  endfacet")
    lines.append("endsolid fixture")
    with open(out, "w") as fh:
        fh.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
