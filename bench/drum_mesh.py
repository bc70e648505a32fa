"""Writes the closed drum of the DEM benchmark (issue 4) as an ASCII STL for
LIGGGHTS: a mantle of `n` flat panels (R = 30 mm, 0 <= z <= 70 mm) and two
end caps (each a zig-zag strip of triangles), the normals pointing into the
drum. With the default n = 360 the panels lie within R (1 - cos(pi / n)) =
1.1 um of the round mantle (LIGGGHTS 3.8 refused the mesh of n = 720).
usage: python3 drum_mesh.py OUT.stl [n]"""
import math
import sys

R, L = 0.030, 0.070


def facet(out, a, b, c, inward):
    """One triangle, its vertices ordered so that their normal is `inward`."""
    u = [b[i] - a[i] for i in range(3)]
    v = [c[i] - a[i] for i in range(3)]
    cr = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
    if sum(cr[i] * inward[i] for i in range(3)) < 0:
        b, c = c, b
    n = inward
    out.append(f"facet normal {n[0]:.9e} {n[1]:.9e} {n[2]:.9e}\n outer loop\n")
    for p in (a, b, c):
        out.append(f"  vertex {p[0]:.12e} {p[1]:.12e} {p[2]:.12e}\n")
    out.append(" endloop\nendfacet\n")


def cap_triangles(n):
    """A zig-zag strip over the ring's vertices 0..n-1 (no vertex in more than
    four triangles: LIGGGHTS refuses a fan's centre shared by all)."""
    tris = []
    lo, hi = 0, n - 1
    while hi - lo >= 2:
        tris.append((lo, lo + 1, hi))
        lo += 1
        if hi - lo >= 2:
            tris.append((lo, hi - 1, hi))
            hi -= 1
    return tris


def main():
    path = sys.argv[1]
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 360
    ring = [(R * math.cos(2 * math.pi * k / n), R * math.sin(2 * math.pi * k / n)) for k in range(n)]
    out = ["solid drum\n"]
    for k in range(n):
        (x0, y0), (x1, y1) = ring[k], ring[(k + 1) % n]
        phi = 2 * math.pi * (k + 0.5) / n
        inward = (-math.cos(phi), -math.sin(phi), 0.0)
        facet(out, (x0, y0, 0.0), (x1, y1, 0.0), (x1, y1, L), inward)
        facet(out, (x0, y0, 0.0), (x1, y1, L), (x0, y0, L), inward)
    for a, b, c in cap_triangles(n):
        for z, nz in ((0.0, 1.0), (L, -1.0)):
            pts = [(ring[i][0], ring[i][1], z) for i in (a, b, c)]
            facet(out, *pts, (0.0, 0.0, nz))
    out.append("endsolid drum\n")
    with open(path + ".tmp", "w") as f:
        f.write("".join(out))
    import os

    os.replace(path + ".tmp", path)


if __name__ == "__main__":
    main()
