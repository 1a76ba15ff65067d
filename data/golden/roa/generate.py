#!/usr/bin/env python3
r"""Golden outputs of the reference toolkit's sampling region of attraction (Najafi's method).

Upstream: https://github.com/dfki-ric-underactuated-lab/torque_limited_simple_pendulum
(DFKI RIC Underactuated Lab, BSD-3-Clause; see data/reference/LICENSE in this repository).

The script imports the UNMODIFIED reference package `simple_pendulum` from the directory given
as its argument (the reference checkout's `software/python`) and calls the reference's own
`najafi_based_sampling` (controllers/lqr/roa/sampling.py) after `np.random.seed(seed)`.  The
only code of our own is the harness: the reference's `LQRController.__init__` does not call
`set_goal`, so the harness calls `set_goal([pi, 0])` (as the reference's own callers do) before
the sampling; the sampling itself calls `set_clip()`.

Cases: m 0.57288 kg, l 0.5 m, b 0.15 N·m·s/rad, F_c 0, g 9.81, I = m·l², Q diag(10, 1), R 1,
torque limits 0.5 / 1 / 2 N·m; n = 10000 samples, rho0 = 100, seeds 0 and 1.

Usage (the reference imports pydrake in roa/utils.py, so a venv with drake is needed):
    ~/.cache/pendulum-refvenv/bin/python data/golden/roa/generate.py <checkout>/software/python
writes najafi.json next to itself.
"""
import json
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
CASES = [(limit, seed) for limit in (0.5, 1.0, 2.0) for seed in (0, 1)]
N = 10000
PARAMS = dict(mass=0.57288, length=0.5, damping=0.15, gravity=9.81, coulomb_fric=0.0)


def main():
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    sys.path.insert(0, sys.argv[1])
    import matplotlib
    matplotlib.use("Agg")
    from simple_pendulum.model.pendulum_plant import PendulumPlant
    from simple_pendulum.controllers.lqr.lqr_controller import LQRController
    from simple_pendulum.controllers.lqr.roa.sampling import najafi_based_sampling

    out = []
    for limit, seed in CASES:
        inertia = PARAMS["mass"] * PARAMS["length"] ** 2
        plant = PendulumPlant(inertia=inertia, torque_limit=limit, **PARAMS)
        ctrl = LQRController(inertia=inertia, torque_limit=limit, Q=np.diag((10, 1)), R=np.array([[1]]), **PARAMS)
        ctrl.set_goal(np.array([np.pi, 0.0]))
        np.random.seed(seed)
        t0 = time.perf_counter()
        rho, M = najafi_based_sampling(plant, ctrl, n=N)
        dt = time.perf_counter() - t0
        out.append(dict(torque_limit_nm=limit, seed=seed, samples=N, rho0=100, rho=float(rho),
                        S=[float(v) for v in np.asarray(M).ravel()],
                        K=[float(v) for v in np.asarray(ctrl.K).ravel()], solve_time_s=dt))
        print(limit, seed, rho, dt)
    meta = dict(numpy=np.__version__, python=sys.version.split()[0],
                params=PARAMS, q_diag=[10, 1], r=1, inertia="m*l^2")
    with open(os.path.join(HERE, "najafi.json"), "w") as f:
        json.dump(dict(meta=meta, cases=out), f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
