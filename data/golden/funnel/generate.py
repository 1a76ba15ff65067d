#!/usr/bin/env python3
r"""S(t) of the reference toolkit's TVLQR on the funnel example's nominal (data/funnel/dircol-n60.csv).

Upstream: https://github.com/dfki-ric-underactuated-lab/torque_limited_simple_pendulum
(DFKI RIC Underactuated Lab, BSD-3-Clause; see data/reference/LICENSE in this repository).

Imports the UNMODIFIED reference package from the directory given as its argument (the
checkout's `software/python`), builds its `TVLQRController` (drake's
FiniteHorizonLinearQuadraticRegulator; Q diag(10, 1), R 2) on the nominal as its example
`verify_tvlqr_roa.py` does (m 0.57288, l 0.5, b 0.15, g 9.81, τ ≤ 2), calls `set_goal([π, 0])`
and writes S(t) at the 60 knots (`controller.tvlqr.S.value(t)`) and its Q_f to
`reference_tvlqr_s.json` next to itself. Needs a venv with drake 1.22:

    ~/.cache/pendulum-refvenv-drake122/bin/python data/golden/funnel/generate.py <checkout>/software/python
"""
import json
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
NOMINAL = os.path.join(HERE, "..", "..", "funnel", "dircol-n60.csv")


def main():
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    sys.path.insert(0, sys.argv[1])
    import matplotlib
    matplotlib.use("Agg")
    from simple_pendulum.controllers.tvlqr.tvlqr import TVLQRController

    d = np.loadtxt(NOMINAL, delimiter=",", skiprows=1)
    dd = {"des_time": d[:, 0], "des_pos": d[:, 1], "des_vel": d[:, 2], "des_tau": d[:, 3]}
    c = TVLQRController(data_dict=dd, mass=0.57288, length=0.5, damping=0.15, gravity=9.81, torque_limit=2)
    c.set_goal([np.pi, 0.0])
    out = dict(
        time_s=[float(t) for t in d[:, 0]],
        S=[[float(v) for v in np.asarray(c.tvlqr.S.value(t)).ravel()] for t in d[:, 0]],
        Qf=[float(v) for v in np.asarray(c.options.Qf).ravel()],
    )
    with open(os.path.join(HERE, "reference_tvlqr_s.json"), "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
