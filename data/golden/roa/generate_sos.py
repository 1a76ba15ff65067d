#!/usr/bin/env python3
r"""Golden outputs of the reference toolkit's SOS regions of attraction of the upright LQR.

Upstream: https://github.com/dfki-ric-underactuated-lab/torque_limited_simple_pendulum
(DFKI RIC Underactuated Lab, BSD-3-Clause; see data/reference/LICENSE in this repository).

The script imports the UNMODIFIED reference package `simple_pendulum` from the directory given
as its argument (the reference checkout's `software/python`) and calls the reference's own
`SOSequalityConstrained` and `SOSlineSearch` (controllers/lqr/roa/sos.py; the line search calls
`rhoVerification` of roa/utils.py). The harness only builds the plant and the controller, as in
generate.py, and records which SDP solver Drake chose (`ChooseBestSolver` on an SDP).

Cases: m 0.57288 kg, l 0.5 m, b 0.15 N·m·s/rad, F_c 0, g 9.81, I = m·l², Q diag(10, 1), R 1,
torque limits 0.5 / 1 / 2 N·m.

Usage (a venv with drake 1.22 and the reference's requirements):
    ~/.cache/pendulum-refvenv-drake122/bin/python data/golden/roa/generate_sos.py <checkout>/software/python
writes sos.json next to itself.
"""
import json
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
LIMITS = (0.5, 1.0, 2.0)
PARAMS = dict(mass=0.57288, length=0.5, damping=0.15, gravity=9.81, coulomb_fric=0.0)


def main():
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    sys.path.insert(0, sys.argv[1])
    import matplotlib
    matplotlib.use("Agg")
    import pydrake
    from pydrake.all import MathematicalProgram, ChooseBestSolver
    from simple_pendulum.model.pendulum_plant import PendulumPlant
    from simple_pendulum.controllers.lqr.lqr_controller import LQRController
    from simple_pendulum.controllers.lqr.roa.sos import SOSequalityConstrained, SOSlineSearch

    probe = MathematicalProgram()
    x = probe.NewIndeterminates(2, "x")
    probe.AddSosConstraint(x[0] ** 2 + x[1] ** 2)
    solver = ChooseBestSolver(probe).name()

    out = []
    for limit in LIMITS:
        inertia = PARAMS["mass"] * PARAMS["length"] ** 2
        plant = PendulumPlant(inertia=inertia, torque_limit=limit, **PARAMS)
        ctrl = LQRController(inertia=inertia, torque_limit=limit, Q=np.diag((10, 1)), R=np.array([[1]]), **PARAMS)
        ctrl.set_goal(np.array([np.pi, 0.0]))
        for name, fn in (("sos-equality", SOSequalityConstrained), ("sos-line-search", SOSlineSearch)):
            times = []
            for _ in range(3):
                t0 = time.perf_counter()
                rho, S = fn(plant, ctrl)
                times.append(time.perf_counter() - t0)
            out.append(dict(method=name, torque_limit_nm=limit, rho=float(rho),
                            S=[float(v) for v in np.asarray(S).ravel()],
                            K=[float(v) for v in np.asarray(ctrl.K).ravel()],
                            solve_time_s=sorted(times)[1]))
            print(name, limit, rho, sorted(times)[1], flush=True)
    meta = dict(numpy=np.__version__, python=sys.version.split()[0], drake=pydrake.__version__ if hasattr(pydrake, "__version__") else "1.22.0",
                sdp_solver=solver, params=PARAMS, q_diag=[10, 1], r=1, inertia="m*l^2",
                solve_time="median of 3 calls")
    with open(os.path.join(HERE, "sos.json"), "w") as f:
        json.dump(dict(meta=meta, cases=out), f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
