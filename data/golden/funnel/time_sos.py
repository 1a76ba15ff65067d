#!/usr/bin/env python3
r"""The reference toolkit's SOS funnel on the funnel example's nominal, timed.

Upstream: https://github.com/dfki-ric-underactuated-lab/torque_limited_simple_pendulum
(DFKI RIC Underactuated Lab, BSD-3-Clause; see data/reference/LICENSE in this repository).

Imports the UNMODIFIED reference package from the directory given as its argument and runs its
`TVsosRhoComputation` (controllers/tvlqr/roa/sos.py) as its example `verify_tvlqr_roa.py`
does: N = 60 knots of data/funnel/dircol-n60.csv, ρ_f from `SOSequalityConstrained` of the top
LQR. Its prints go to /dev/null. Writes `reference_sos.json` (ρ per knot, time); it ends only
if every ρ step succeeds (a failed one is retried unchanged). On this machine: 165 s.

    timeout 1800 ~/.cache/pendulum-refvenv-drake122/bin/python data/golden/funnel/time_sos.py <checkout>/software/python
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
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    sys.path.insert(0, sys.argv[1])
    import matplotlib
    matplotlib.use("Agg")
    from simple_pendulum.model.pendulum_plant import PendulumPlant
    from simple_pendulum.controllers.tvlqr.tvlqr import TVLQRController
    from simple_pendulum.controllers.lqr.lqr_controller import LQRController
    from simple_pendulum.controllers.lqr.roa.sos import SOSequalityConstrained
    from simple_pendulum.controllers.tvlqr.roa.sos import TVsosRhoComputation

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
    t0 = time.perf_counter()
    with open(os.devnull, "w") as null, contextlib.redirect_stdout(null):
        rho, _ = TVsosRhoComputation(pendulum, controller, T, len(T), rhof)
    dt = time.perf_counter() - t0
    out = dict(rho_final=float(rhof), rho=[float(r) for r in rho], solve_time_s=dt)
    with open(os.path.join(HERE, "reference_sos.json"), "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")
    print(rho[0], rhof, dt)


if __name__ == "__main__":
    main()
