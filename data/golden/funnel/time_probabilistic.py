#!/usr/bin/env python3
r"""The reference toolkit's probabilistic funnel on the funnel example's nominal, timed.

Upstream: https://github.com/dfki-ric-underactuated-lab/torque_limited_simple_pendulum
(DFKI RIC Underactuated Lab, BSD-3-Clause; see data/reference/LICENSE in this repository).

Imports the UNMODIFIED reference package from the directory given as its argument and runs its
`TVprobRhoComputation` (controllers/tvlqr/roa/probabilistic.py) as its example
`verify_tvlqr_roa.py` does — N = 60 knots of data/funnel/dircol-n60.csv, nSimulations = 100,
ρ_f from `SOSequalityConstrained` of the top LQR — after `np.random.seed(seed)`; its per-
simulation prints go to /dev/null. The only harness change: the nominal states are passed
as a (2, N) array (see below). Writes `reference_probabilistic.json` (ρ per knot, time).

    ~/.cache/pendulum-refvenv-drake122/bin/python data/golden/funnel/time_probabilistic.py <checkout>/software/python [seed]
"""
import contextlib
import json
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
NOMINAL = os.path.join(HERE, "..", "..", "funnel", "dircol-n60.csv")


def main():
    if len(sys.argv) not in (2, 3):
        raise SystemExit(__doc__)
    seed = int(sys.argv[2]) if len(sys.argv) == 3 else 0
    sys.path.insert(0, sys.argv[1])
    import matplotlib
    matplotlib.use("Agg")
    from simple_pendulum.model.pendulum_plant import PendulumPlant
    from simple_pendulum.controllers.tvlqr.tvlqr import TVLQRController
    from simple_pendulum.controllers.lqr.lqr_controller import LQRController
    from simple_pendulum.controllers.lqr.roa.sos import SOSequalityConstrained
    from simple_pendulum.controllers.tvlqr.roa.probabilistic import TVprobRhoComputation

    p = dict(mass=0.57288, length=0.5, damping=0.15, gravity=9.81)
    d = np.loadtxt(NOMINAL, delimiter=",", skiprows=1)
    T, X, U = d[:, 0], d[:, 1:3], d[:, 3]
    pendulum = PendulumPlant(coulomb_fric=0.0, inertia=None, torque_limit=2, **p)
    dd = {"des_time": T, "des_pos": X[:, 0], "des_vel": X[:, 1], "des_tau": U}
    controller = TVLQRController(data_dict=dd, torque_limit=2, **p)
    lqr = LQRController(torque_limit=2, **p)
    lqr.set_goal([np.pi, 0.0])
    rhof, _ = SOSequalityConstrained(pendulum, lqr)
    controller.set_goal([np.pi, 0.0])
    np.random.seed(seed)
    t0 = time.perf_counter()
    with open(os.devnull, "w") as null, contextlib.redirect_stdout(null):
        # X.T: the function indexes np.array(x0_t).T[k] as state k, so it needs the (2, N)
        # layout; the example's X (N, 2) raises IndexError at the first knot.
        rho, _ = TVprobRhoComputation(pendulum, controller, X.T, T, len(T), 100, rhof)
    dt = time.perf_counter() - t0
    out = dict(seed=seed, rho_final=float(rhof), rho=[float(r) for r in rho], solve_time_s=dt,
               S0=[float(v) for v in np.asarray(controller.tvlqr.S.value(T[0])).ravel()])
    with open(os.path.join(HERE, "reference_probabilistic.json"), "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")
    print(rho[0], rhof, dt)


if __name__ == "__main__":
    main()
