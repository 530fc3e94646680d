#!/usr/bin/env python3
"""Writes assets/meshes/skirt.obj: a flared skirt, a truncated cone open at both ends, whose
(u, v) are its development (the cone unrolled flat, in metres), so the rest shape is exactly the
3-D shape and the cloth starts unstretched. Run once; the OBJ is committed.

The waist ring (the first `around` vertices, indices 0 .. around - 1) is at y = 0 with radius
`waist`; the hem `length` below with radius `hem`. Faces wind counter-clockwise seen from
outside, so the cloth's front faces out."""
import math
import sys

around, rings = 40, 18  # vertices around, rings from waist to hem
waist, hem, length = 0.15, 0.5, 0.55  # m

slant = math.hypot(hem - waist, length)
inner = waist * slant / (hem - waist)  # apex to waist along the unrolled cone, m
sector = 2.0 * math.pi * waist / inner  # the unrolled cone's angle, rad

out = sys.stdout if len(sys.argv) < 2 else open(sys.argv[1], "w")
out.write("# largesteps skirt: tools/make_skirt_obj.py (waist %.2f m, hem %.2f m, length %.2f m)\n"
          % (waist, hem, length))
for k in range(rings):
    t = k / (rings - 1)
    radius, y = waist + (hem - waist) * t, -length * t
    for j in range(around):
        angle = 2.0 * math.pi * j / around
        out.write("v %.6f %.6f %.6f\n" % (radius * math.sin(angle), y, radius * math.cos(angle)))
# (u, v) per ring and per angle step, one more column than vertices: the seam's second side.
for k in range(rings):
    distance = inner + slant * k / (rings - 1)
    for j in range(around + 1):
        angle = sector * j / around
        out.write("vt %.6f %.6f\n" % (distance * math.sin(angle), -distance * math.cos(angle)))
def vertex(k, j):
    return k * around + (j % around) + 1
def texture(k, j):
    return k * (around + 1) + j + 1
for k in range(rings - 1):
    for j in range(around):
        a, b = (k, j), (k, j + 1)
        c, d = (k + 1, j + 1), (k + 1, j)
        # Alternate the diagonal so the mesh has no preferred shear direction.
        if (j + k) % 2 == 0:
            faces = [(a, d, c), (a, c, b)]
        else:
            faces = [(a, d, b), (b, d, c)]
        for face in faces:
            out.write("f " + " ".join("%d/%d" % (vertex(*p), texture(*p)) for p in face) + "\n")
