"""Pinocchio's ABA and RNEA timed on the 12-DoF model m1 of tests/reference/multibody.py.

m1 is the "pelvis with two legs" tree (12 joints: 10 revolute and 2 prismatic, all with random,
non-axis-aligned axes, so Pinocchio uses its Unaligned joint models), read from
tests/reference/fixtures/multibody/m1.urdf (run tests/reference/multibody.py first if it is
missing). 10,000 random states (q uniform in [-pi, pi] / [-0.5, 0.5] m, v and a ~ N(0, 1), tau ~
N(0, 5^2)) are made beforehand; each timing is the median over 20 repeats of one pass over all
of them, reported in microseconds per state.

* "pin.aba / pin.rnea, Python loop": one Python call per state. Includes the Python loop, the
  boost-python dispatch, the numpy -> Eigen argument conversion and the allocation of the
  returned array, on top of the C++ algorithm. pin.aba's default is Convention.LOCAL (the
  classic local-frame ABA); Convention.WORLD (world-frame variant, same result to ~1e-12) is
  timed too, because that is what abaInParallel runs (include/pinocchio/src/algorithm/parallel/
  aba.hxx calls aba(..., Convention::WORLD)).
* "pin.abaInParallel / pin.rneaInParallel, 1 thread" (ModelPool): the whole batch (nq x 10000, column per
  state, Fortran order) in one Python call, written into a preallocated output; the loop over
  states runs in Pinocchio's compiled C++ (libpinocchio, the same build pin.aba calls), so this
  is close to the algorithm's own cost. Its difference to the loop of the same algorithm (aba
  WORLD, rnea) is the per-call overhead.
* The same with 2 threads (the project's machines have 2 cores), when more than one CPU is there;
  noisy whenever anything else runs on the machine.
Results of the batched calls are checked against the per-call ones.

    python3 stages/body/benches/pinocchio_timing.py

Needs pin==4.1.0 (tests/reference/requirements.txt). Timings depend on the machine.
"""
import math
import os
import pathlib
import statistics
import time

import numpy as np
import pinocchio as pin

ROOT = pathlib.Path(__file__).resolve().parents[3]
URDF = ROOT / "tests" / "reference" / "fixtures" / "multibody" / "m1.urdf"
N_CALLS = 10_000
REPEATS = 20

model = pin.buildModelFromUrdf(str(URDF))
assert model.nq == model.nv == 12, (model.nq, model.nv)
data = model.createData()

rng = np.random.default_rng(20261212)
Q = np.zeros((N_CALLS, model.nq))
for jm in model.joints[1:]:
    lim = math.pi if "Revolute" in jm.shortname() else 0.5
    Q[:, jm.idx_q] = rng.uniform(-lim, lim, N_CALLS)
V = rng.standard_normal((N_CALLS, model.nv))
TAU = 5.0 * rng.standard_normal((N_CALLS, model.nv))
A = rng.standard_normal((N_CALLS, model.nv))
qs, vs, taus, accs = list(Q), list(V), list(TAU), list(A)  # one contiguous array per state


def median_us(fn):
    times = []
    for _ in range(REPEATS):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times) / N_CALLS * 1e6


def loop_aba():
    for q, v, tau in zip(qs, vs, taus):
        pin.aba(model, data, q, v, tau)


def loop_aba_world():
    for q, v, tau in zip(qs, vs, taus):
        pin.aba(model, data, q, v, tau, pin.Convention.WORLD)


def loop_rnea():
    for q, v, a in zip(qs, vs, accs):
        pin.rnea(model, data, q, v, a)


print(f"pinocchio {pin.__version__}, model m1: nq = nv = {model.nv}, {N_CALLS} states, "
      f"median of {REPEATS} repeats")
print(f"pin.aba (LOCAL, default), Python loop (call overhead included): {median_us(loop_aba):8.3f} us/call")
print(f"pin.aba (WORLD),          Python loop (call overhead included): {median_us(loop_aba_world):8.3f} us/call")
print(f"pin.rnea,                 Python loop (call overhead included): {median_us(loop_rnea):8.3f} us/call")

# Batched: columns are states, column-major so Eigen reads and writes in place.
Qb, Vb, TAUb, Ab = (np.asfortranarray(x.T) for x in (Q, V, TAU, A))
out = np.asfortranarray(np.zeros((model.nv, N_CALLS)))
ref_aba = np.array([pin.aba(model, data, q, v, t).copy() for q, v, t in zip(qs, vs, taus)]).T
ref_rnea = np.array([pin.rnea(model, data, q, v, a).copy() for q, v, a in zip(qs, vs, accs)]).T
threads = [1, 2] if (os.cpu_count() or 1) >= 2 else [1]
for n in threads:
    pool = pin.ModelPool(model, n)
    pin.abaInParallel(n, pool, Qb, Vb, TAUb, out)
    assert np.allclose(out, ref_aba, rtol=1e-12, atol=1e-9), "abaInParallel differs from pin.aba"
    us = median_us(lambda: pin.abaInParallel(n, pool, Qb, Vb, TAUb, out))
    print(f"pin.abaInParallel (WORLD), {n} thread{'s' if n > 1 else ' '}, one call per batch:   {us:8.3f} us/state")
    pin.rneaInParallel(n, pool, Qb, Vb, Ab, out)
    assert np.allclose(out, ref_rnea, rtol=1e-12, atol=1e-9), "rneaInParallel differs from pin.rnea"
    us = median_us(lambda: pin.rneaInParallel(n, pool, Qb, Vb, Ab, out))
    print(f"pin.rneaInParallel,        {n} thread{'s' if n > 1 else ' '}, one call per batch:   {us:8.3f} us/state")
