# The peer benchmark scene in YADE (bench/peers/README.md), one thread:
#   yade -j1 -n -x yade_run.py PACKING.txt NSTEPS
# ViscElMat combines the two grains' stiffnesses in series, so kn = ks = 2e6 N/m per material gives
# 1e6 N/m per contact. YADE's dashpot is a constant per contact: cn = 1.336 N s/m per contact gives
# restitution 0.2 for a pair of mean grains (the other codes scale it by the pair's mass).
# Prints TIMED_SECONDS (a clock around the timed steps, after one untimed step that builds the
# interactions) and CONTACTS_PER_GRAIN.
import math
import sys
import time

from yade import *
from yade import utils

packing, nsteps = sys.argv[1], int(sys.argv[2])
with open(packing) as f:
    header = f.readline()
    rows = [line.split() for line in f if line.strip()]
box = dict(t.split('=', 1) for t in header.split() if '=' in t)
sides = [float(box[k]) for k in ('Lx', 'Ly', 'Lz')]

grain = O.materials.append(ViscElMat(kn=2e6, ks=2e6, cn=2 * 1.336, cs=0.0, density=3000,
                                     frictionAngle=math.atan(0.2)))
wall = O.materials.append(ViscElMat(kn=2e6, ks=2e6, cn=2 * 1.336, cs=0.0, density=3000,
                                    frictionAngle=0.0))
for x, y, z, r in rows:
    O.bodies.append(utils.sphere((float(x), float(y), float(z)), float(r), material=grain))
walls = set()
for axis, side in enumerate(sides):
    for position in (0.0, side):
        walls.add(O.bodies.append(utils.wall(position, axis=axis, sense=0, material=wall)))
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Wall_Aabb()], verletDist=1.0e-4),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Wall_Sphere_ScGeom()],
                    [Ip2_ViscElMat_ViscElMat_ViscElPhys()],
                    [Law2_ScGeom_ViscElPhys_Basic()]),
    NewtonIntegrator(damping=0.0, gravity=(0, 0, 0)),
]
O.dt = 1.0e-7
O.run(1, True)
start = time.time()
O.run(nsteps, True)
timed = time.time() - start
pairs = sum(1 for i in O.interactions
            if i.isReal and i.id1 not in walls and i.id2 not in walls)
print('TIMED_SECONDS %.6f' % timed)
print('CONTACTS_PER_GRAIN %.4f' % (2.0 * pairs / len(rows)))
