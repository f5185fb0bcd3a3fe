# ESyS-Particle BrittleBeam bar for the side-by-side comparison (tests/bench/peers/run.sh):
# N rotational discs on a hexagonal lattice (2D), every nearest-neighbour pair bonded by an
# elastic-brittle beam (BrittleBeamPrms, unbreakable thresholds), frictional contacts between all
# touching discs (RotFrictionPrms), small random initial velocities, no walls. Prints the measured
# particle-steps per second. Run: esysparticle esys_bar.py N STEPS
import random
import sys
import time

from esys.lsm import *
from esys.lsm.geometry import *
from esys.lsm.util import BoundingBox, Vec3

n_target = int(sys.argv[1]) if len(sys.argv) > 1 else 10000
steps = int(sys.argv[2]) if len(sys.argv) > 2 else 200
ny = int((n_target / 2.0) ** 0.5 / 0.93) or 1  # a bar twice as long as high (rows √3/2 apart)
nx = max(1, n_target // ny)
r = 0.5
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1, 1, 1])
sim.initNeighbourSearch(particleType="RotSphere", gridSpacing=2.5 * r, verletDist=0.2 * r)
sim.setSpatialDomain(BoundingBox(Vec3(-5, -5, -1), Vec3(nx + 5, ny + 5, 1)))
sim.force2dComputations(True)
sim.setTimeStepSize(1e-3)
sim.setNumTimeSteps(steps)
rng = random.Random(1)
pid = 0
ids = {}
for j in range(ny):
    for i in range(nx):
        x = i * 2 * r + (r if j % 2 else 0.0)
        y = j * 2 * r * 0.8660254037844386
        p = RotSphere(id=pid, posn=Vec3(x, y, 0.0), radius=r, mass=1.0)
        p.setLinearVelocity(Vec3(1e-3 * rng.uniform(-1, 1), 1e-3 * rng.uniform(-1, 1), 0.0))
        sim.createParticle(p)
        ids[(i, j)] = pid
        pid += 1
bonds = []
for (i, j), a in ids.items():
    nbrs = [(i + 1, j)]
    nbrs += [(i, j + 1), (i + 1, j + 1)] if j % 2 else [(i - 1, j + 1), (i, j + 1)]
    for q in nbrs:
        if q in ids:
            bonds.append(TaggedIdConnection(a, ids[q], 0))
sim.createConnections(bonds)
sim.createInteractionGroup(BrittleBeamPrms(name="beams", youngsModulus=1.0e3, poissonsRatio=0.25,
                                           cohesion=1.0e9, tanAngle=1.0, tag=0))
sim.createInteractionGroup(RotFrictionPrms(name="friction", normalK=1.0e3, dynamicMu=0.3, shearK=1.0e2,
                                           staticMu=0.3, scaling=True))
sim.createExclusion(interactionName1="beams", interactionName2="friction")
warm = max(10, steps // 10)
sim.setNumTimeSteps(warm + steps)
for _ in range(warm):
    sim.runTimeStep()
t0 = time.time()
for _ in range(steps):
    sim.runTimeStep()
wall = time.time() - t0
sim.exit()
print("esys-particle particles %d bonds %d steps %d wall %.3f rate %.4g" % (pid, len(bonds), steps, wall, pid * steps / wall))
