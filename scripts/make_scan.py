#!/usr/bin/env python3
"""Writes scenarios/scans/puma560_box.ply: what a depth camera at (1.4, 0.6, 1.4) in the PUMA 560
cell sees of a 16 cm box hanging at (0.5, 0.15, 0.75), on the arm's path from the table to the
shelf: the returns of a 96 x 96 ray grid aimed at the box, each on the box or, past it, on a
wall at x = -1.6 (beyond the arm's reach). Binary little-endian PLY, float x, y, z [m].

usage: make_scan.py [OUT]
"""
import math
import pathlib
import struct
import sys

ORIGIN = (1.4, 0.6, 1.4)
BOX_CENTRE, BOX_HALF = (0.5, 0.15, 0.75), 0.08
WALL_X = -1.6


def hit_box(o, d):
    t0, t1 = 0.0, math.inf
    for i in range(3):
        lo, hi = BOX_CENTRE[i] - BOX_HALF, BOX_CENTRE[i] + BOX_HALF
        if abs(d[i]) < 1e-12:
            if not lo <= o[i] <= hi:
                return None
            continue
        a, b = (lo - o[i]) / d[i], (hi - o[i]) / d[i]
        t0, t1 = max(t0, min(a, b)), min(t1, max(a, b))
    return t0 if t0 <= t1 else None


def main():
    out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else
                       pathlib.Path(__file__).resolve().parents[1] / "scenarios" / "scans" / "puma560_box.ply")
    # Camera axes: forward at the box, a 30° field of view.
    f = [BOX_CENTRE[i] - ORIGIN[i] for i in range(3)]
    n = math.sqrt(sum(v * v for v in f))
    f = [v / n for v in f]
    right = [f[1], -f[0], 0.0]
    rn = math.sqrt(sum(v * v for v in right))
    right = [v / rn for v in right]
    up = [right[1] * f[2] - right[2] * f[1], right[2] * f[0] - right[0] * f[2],
          right[0] * f[1] - right[1] * f[0]]
    points = []
    side, half = 96, math.tan(math.radians(15.0))
    for r in range(side):
        for c in range(side):
            u, v = (2 * (c + 0.5) / side - 1) * half, (2 * (r + 0.5) / side - 1) * half
            d = [f[i] + u * right[i] + v * up[i] for i in range(3)]
            t = hit_box(ORIGIN, d)
            if t is None:
                t = (WALL_X - ORIGIN[0]) / d[0]
            points.append(tuple(ORIGIN[i] + t * d[i] for i in range(3)))
    header = ("ply\nformat binary_little_endian 1.0\ncomment armplan scripts/make_scan.py\n"
              f"element vertex {len(points)}\nproperty float x\nproperty float y\n"
              "property float z\nend_header\n").encode()
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_bytes(header + b"".join(struct.pack("<3f", *p) for p in points))
    print(f"wrote {out}: {len(points)} points")


if __name__ == "__main__":
    main()
