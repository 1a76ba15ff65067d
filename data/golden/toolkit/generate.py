#!/usr/bin/env python3
r"""Golden data from the UNMODIFIED reference toolkit.

Upstream: https://github.com/dfki-ric-underactuated-lab/torque_limited_simple_pendulum
(DFKI RIC Underactuated Lab, BSD-3-Clause; see data/reference/LICENSE in this repository).

This script imports the reference Python package `simple_pendulum` from a directory you give it
(the reference checkout's `software/python`) and runs the reference code itself -- it never
re-implements the reference.  The only code of our own is the harness: the list of inputs, a
constant-torque "controller" for the clipping run, thin subclasses of the two iLQR calculators
that RECORD (never change) the intermediate values of every iteration, and the CSV writer.

Pinning the source version
--------------------------
The reference copy used here has no git metadata, so the version is pinned by a content hash:

    sha256 over the text  "<sha256 of file>  <path>\n"  for every regular file under
    software/python/simple_pendulum (paths relative to software/python, '/' separators,
    __pycache__ directories and *.pyc files excluded), lines sorted by path (byte order).

That is exactly what coreutils print, so it can be checked without Python:

    cd <checkout>/software/python
    find simple_pendulum -type f ! -path '*/__pycache__/*' ! -name '*.pyc' -print0 \
        | LC_ALL=C sort -z | xargs -0 sha256sum | sha256sum

The expected value is EXPECTED_TREE_SHA256 below (118 files).  On a mismatch the script refuses
to run unless --allow-mismatch is given (then it warns and records the hash it found).

Environment used for the committed goldens (MANIFEST.csv records, per file, the versions of
the interpreter that produced it):
  * main venv:    Python 3.11.7, numpy 2.4.6, scipy 1.17.1, sympy 1.14.0, pandas 3.1.2,
                  PyYAML 6.0.5, drake 1.51.1 (pip)     -> simulator, controllers, benchmark, iLQR
  * legacy venv:  Python 3.11.7, numpy 1.26.4, scipy 1.11.4, sympy 1.14.0, pandas 2.2.3,
                  PyYAML 6.0.5, drake 1.22.0 (pip)     -> iLQR-MPC (both calculators) and TVLQR.
    The unmodified reference cannot run these two on the main venv: iLQR_MPC_controller.py ends
    with float() of a 1-element array (a TypeError since numpy 2), and tvlqr.py passes
    (N, 1)-shaped break times that drake 1.51's PiecewisePolynomial rejects.

Usage
-----
    REFERENCE_PYTHON=<checkout>/software/python \
    LEGACY_PYTHON=~/.cache/pendulum-refvenv-drake122/bin/python \
    ~/.cache/pendulum-refvenv/bin/python data/golden/toolkit/generate.py

    options: --reference DIR (instead of REFERENCE_PYTHON), --out DIR (default: this directory),
             --parts sim,controllers,mpc,tvlqr,benchmark,ilqr (default: all),
             --allow-mismatch, --legacy-python PY (instead of LEGACY_PYTHON)

The iLQR-MPC and TVLQR parts always run as child processes of this script, under LEGACY_PYTHON
if given, else under the current interpreter (a part that fails there is reported and skipped):
  * `mpc_drake` / `mpc_sympy`: the iLQR-MPC controller picks the drake calculator whenever
    `import pydrake` works, so the sympy variant runs in a child in which `pydrake` is blocked
    (sys.modules["pydrake"] = None -> ModuleNotFoundError, the reference's own fallback path).
  * `tvlqr`.
pandas < 3 parses some of the trajectory CSV's '%.18e' values 1 ulp away from the correctly
rounded double; where the reference's load_trajectory disagrees with an exact parse, the exact
values are used (MANIFEST.csv says which loader was used in the `inputs` column).

Float output: every float64 is written with Python's repr (shortest string that round-trips,
at most 17 significant digits); "None" is the Python value None (e.g. LQR outside its torque
limit); "inf"/"nan" as Python prints them.
"""

import argparse
import csv
import hashlib
import io
import json
import math
import os
import platform
import subprocess
import sys
import tempfile
import time

sys.dont_write_bytecode = True  # never write __pycache__ into the reference checkout

EXPECTED_TREE_SHA256 = "aa66b4214a786e4fafda0e23d05d03a81114a2227fe0f53442bc512ee47a76b6"
EXPECTED_TREE_FILES = 118
UPSTREAM = "https://github.com/dfki-ric-underactuated-lab/torque_limited_simple_pendulum"

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.abspath(os.path.join(HERE, "..", "..", ".."))
DATA_REF = os.path.join(REPO, "data", "reference")
ILQR_TRAJ = os.path.join(DATA_REF, "trajectories", "ilqr.csv")      # = data/trajectories/ilqr/trajectory.csv upstream
GRAVITY_YAML = os.path.join(DATA_REF, "parameters", "sp_parameters_gravity.yaml")

PI = math.pi

# The 20 deterministic controller inputs (rad, rad/s).  Chosen to hit the branches:
# energy-shaping kick region (|θ|, |θ̇| < 0.05, raw angle) and its boundary, the LQR region near
# the top (inside / outside its torque limit), wrapped angles (−π+, 2π, 3π, 10, −7),
# θ̇ = 0 exactly (sign(0) = 0) and large velocities.
STATES = [
    (0.0, 0.0),
    (0.04, -0.04),
    (0.05, 0.0),
    (-0.049, 0.049),
    (1.0, 0.0),
    (-1.0, 2.0),
    (2.0, -3.0),
    (PI, 0.0),
    (PI - 0.1, 0.2),
    (PI + 0.3, -0.5),
    (-PI + 0.05, 0.1),
    (3.0 * PI, 0.0),
    (2.0 * PI, 0.01),
    (-2.5, 5.0),
    (0.5, -6.0),
    (4.0, 1.5),
    (PI, 1e-9),
    (3.0, -0.05),
    (10.0, -10.0),
    (-7.0, 0.7),
]

# TVLQR call times (s): on and between knots of the 10 s iLQR trajectory (dt 0.01, last knot
# 9.99), the last knot, and after it (time-invariant LQR branch).
TVLQR_TIMES = [0.0, 0.005, 0.01, 0.5, 1.0, 1.234, 2.0, 2.5, 3.0, 3.5,
               4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 9.5, 9.99, 10.0, 12.0]


# --------------------------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------------------------

def tree_hash(ref_python):
    root = os.path.join(ref_python, "simple_pendulum")
    if not os.path.isdir(root):
        raise SystemExit(f"no simple_pendulum package under {ref_python!r}")
    entries = []
    for dirpath, dirnames, filenames in os.walk(root):
        dirnames[:] = [d for d in dirnames if d != "__pycache__"]
        for fn in filenames:
            if fn.endswith(".pyc"):
                continue
            full = os.path.join(dirpath, fn)
            if not os.path.isfile(full) or os.path.islink(full):
                continue
            rel = os.path.relpath(full, ref_python).replace(os.sep, "/")
            with open(full, "rb") as f:
                entries.append((rel.encode(), hashlib.sha256(f.read()).hexdigest()))
    entries.sort(key=lambda e: e[0])
    manifest = b"".join(h.encode() + b"  " + rel + b"\n" for rel, h in entries)
    return hashlib.sha256(manifest).hexdigest(), len(entries)


def fmt(v):
    if v is None:
        return "None"
    if isinstance(v, (bool,)):
        return "1" if v else "0"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return v
    try:
        import numpy as np
        if isinstance(v, np.ndarray):
            v = v.reshape(-1)
            assert v.size == 1, v
            v = v[0]
        if isinstance(v, (np.bool_,)):
            return "1" if bool(v) else "0"
        if isinstance(v, np.integer):
            return str(int(v))
    except ImportError:
        pass
    return repr(float(v))


def versions():
    out = {"python": platform.python_version()}
    for mod in ("numpy", "scipy", "sympy", "pandas", "yaml"):
        try:
            m = __import__(mod)
            out[mod if mod != "yaml" else "pyyaml"] = m.__version__
        except Exception:
            out[mod if mod != "yaml" else "pyyaml"] = "absent"
    if sys.modules.get("pydrake", 0) is None:
        out["drake"] = "blocked"
    else:
        try:
            import pydrake
            out["drake"] = getattr(pydrake, "__version__", None) or _dist_version("drake")
        except Exception:
            out["drake"] = "absent"
    return out


def _dist_version(name):
    try:
        from importlib.metadata import version
        return version(name)
    except Exception:
        return "unknown"


class Writer:
    """Collects the files written by one part, for MANIFEST.csv."""

    def __init__(self, out_dir):
        self.out_dir = out_dir
        self.files = []

    def write(self, name, header, rows, inputs):
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(header)
        for r in rows:
            assert len(r) == len(header), (name, r)
            w.writerow([fmt(x) for x in r])
        data = buf.getvalue().encode()
        with open(os.path.join(self.out_dir, name), "wb") as f:
            f.write(data)
        self.files.append({"file": name, "rows": len(rows),
                           "sha256": hashlib.sha256(data).hexdigest(), "inputs": inputs,
                           **versions()})
        print(f"  wrote {name} ({len(rows)} rows)")


def load_traj(path):
    """The reference's own loader (pandas); checked against a correctly rounded parse."""
    import numpy as np
    from simple_pendulum.utilities.process_data import load_trajectory
    dd = load_trajectory(path)
    exact = np.loadtxt(path, skiprows=1, delimiter=",")
    loader = "process_data.load_trajectory"
    for i, k in enumerate(["des_time", "des_pos", "des_vel", "des_tau"]):
        n_diff = int(np.sum(dd[k] != exact[:, i]))
        if n_diff:
            # pandas < 3 parses some '%.18e' values 1 ulp off the correctly rounded value;
            # the goldens are meant for an implementation that parses exactly, so use the
            # exact values (the controllers themselves stay unmodified).
            print(f"  note: load_trajectory differs from the exact parse in {n_diff} values of "
                  f"{k} (pandas {__import__('pandas').__version__}); using the exact values")
            dd[k] = exact[:, i].copy()
            loader = "np.loadtxt (pandas parse inexact)"
    return dd, loader


def sha256_file(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


# --------------------------------------------------------------------------------------------
# part 1: simulator
# --------------------------------------------------------------------------------------------

class ConstantTorque:
    """Harness controller asking for a fixed torque (the plant clips it)."""

    def __init__(self, tau):
        self.tau = tau

    def get_control_output(self, meas_pos=None, meas_vel=None, meas_tau=None, meas_time=None):
        return None, None, self.tau


def part_sim(w):
    from simple_pendulum.model.pendulum_plant import PendulumPlant
    from simple_pendulum.simulation.simulation import Simulator

    def plant():
        return PendulumPlant(mass=0.57288, length=0.5, damping=0.10, gravity=9.81,
                             coulomb_fric=0.05, inertia=None, torque_limit=2.5)

    header = ["step", "time_s", "pos_rad", "vel_rad_per_s", "tau_cmd_Nm"]
    desc = ("PendulumPlant(m 0.57288, l 0.5, b 0.10, coulomb 0.05, g 9.81, inertia None, "
            "torque_limit 2.5); Simulator.simulate(t0 0, x0 [1.0, 0.0], tf 5, dt 0.01")
    for integ, name in (("euler", "sim_free_euler.csv"), ("runge_kutta", "sim_free_rk4.csv")):
        sim = Simulator(plant=plant())
        T, X, U = sim.simulate(t0=0.0, x0=[1.0, 0.0], tf=5.0, dt=0.01, controller=None,
                               integrator=integ)
        rows = [[k + 1, T[k], X[k][0], X[k][1], U[k]] for k in range(len(T))]
        w.write(name, header, rows, desc + f", controller None, integrator {integ!r})")
    sim = Simulator(plant=plant())
    T, X, U = sim.simulate(t0=0.0, x0=[1.0, 0.0], tf=5.0, dt=0.01,
                           controller=ConstantTorque(5.0), integrator="runge_kutta")
    rows = [[k + 1, T[k], X[k][0], X[k][1], U[k]] for k in range(len(T))]
    w.write("sim_clipped_5Nm_rk4.csv", header, rows,
            desc + ", controller constant 5.0 N·m (clipped to 2.5 inside forward_dynamics), "
                   "integrator 'runge_kutta')")


# --------------------------------------------------------------------------------------------
# part 2: controllers
# --------------------------------------------------------------------------------------------

CTRL_HEADER = ["call", "meas_pos_rad", "meas_vel_rad_per_s", "meas_time_s",
               "des_pos_rad", "des_vel_rad_per_s", "des_tau_Nm"]


def run_calls(ctrl, calls, extra=None):
    """calls: list of (call index, pos, vel, time); scalars passed as the benchmarker does."""
    rows = []
    for (k, p, v, t) in calls:
        dp, dv, tau = ctrl.get_control_output(meas_pos=p, meas_vel=v, meas_tau=0.0, meas_time=t)
        row = [k, p, v, t, dp, dv, tau]
        if extra is not None:
            row += extra(ctrl, k, p, v, t)
        rows.append(row)
    return rows


def state_calls(dt):
    return [(k, STATES[k][0], STATES[k][1], k * dt) for k in range(len(STATES))]


def part_controllers(w):
    import numpy as np
    import yaml
    from simple_pendulum.controllers.open_loop.open_loop import (OpenLoopController,
                                                                OpenLoopAndLQRController)
    from simple_pendulum.controllers.pid.pid import PIDController
    from simple_pendulum.controllers.gravity_compensation.gravity_compensation import \
        GravityCompController
    from simple_pendulum.controllers.lqr.lqr_controller import LQRController
    from simple_pendulum.controllers.energy_shaping.energy_shaping_controller import (
        EnergyShapingController, EnergyShapingAndLQRController)

    m, l, g = 0.57288, 0.5, 9.81
    goal = [np.pi, 0.0]
    traj_sha = sha256_file(ILQR_TRAJ)

    # open loop and PID: counter based; 1010 calls with STATES[k % 20], times k·0.01;
    # rows for calls 0..19 and 995..1009 (the trajectory has 1000 rows).
    keep = set(range(20)) | set(range(995, 1010))
    long_calls = [(k, STATES[k % 20][0], STATES[k % 20][1], k * 0.01) for k in range(1010)]

    dd, loader = load_traj(ILQR_TRAJ)
    ol = OpenLoopController(dd)
    ol.set_goal(goal)
    ol.init(x0=[0.0, 0.0])
    rows = [r for r in run_calls(ol, long_calls) if r[0] in keep]
    w.write("controller_open_loop.csv", CTRL_HEADER, rows,
            f"OpenLoopController(iLQR trajectory, {loader}, sha256 {traj_sha[:12]}); "
            "1010 calls, rows 0-19 and 995-1009")

    dd, loader = load_traj(ILQR_TRAJ)
    pid = PIDController(data_dict=dd, Kp=1.0, Ki=1.0, Kd=1.0)
    pid.set_goal(goal)
    pid.init(x0=[0.0, 0.0])
    rows = [r for r in run_calls(pid, long_calls) if r[0] in keep]
    w.write("controller_pid.csv", CTRL_HEADER, rows,
            f"PIDController(iLQR trajectory, Kp 1, Ki 1, Kd 1, use_feed_forward True; {loader}); "
            "1010 calls, rows 0-19 and 995-1009")

    with open(GRAVITY_YAML) as f:
        gparams = yaml.safe_load(f)
    gc = GravityCompController(gparams)
    rows = run_calls(gc, state_calls(0.001))
    w.write("controller_gravity_compensation.csv", CTRL_HEADER, rows,
            "GravityCompController(sp_parameters_gravity.yaml: mass 0.546, length 0.4, "
            "gravity 9.81); times k·0.001")

    lqr = LQRController(mass=m, length=l, damping=0.15, coulomb_fric=0.0, gravity=g,
                        torque_limit=2.0, Q=np.diag([10, 1]), R=np.array([[1]]),
                        compute_RoA=False)
    lqr.set_goal(goal)
    rows = run_calls(lqr, state_calls(0.01))
    w.write("controller_lqr.csv", CTRL_HEADER, rows,
            "LQRController(m 0.57288, l 0.5, b 0.15, cf 0, g 9.81, tl 2.0, Q diag(10,1), R 1) "
            "as examples/sim_lqr.py; set_goal([pi, 0])")

    es = EnergyShapingController(m, l, 0.15, g)
    es.set_goal(goal)
    rows = run_calls(es, state_calls(0.01))
    w.write("controller_energy_shaping.csv", CTRL_HEADER, rows,
            "EnergyShapingController(0.57288, 0.5, 0.15, 9.81) (tl default 2.0, k 1) as "
            "examples/plot_controller.py; set_goal([pi, 0])")

    esl = EnergyShapingAndLQRController(mass=m, length=l, damping=0.10, coulomb_fric=0.0,
                                        gravity=g, torque_limit=1.5, k=1.0, Q=np.diag([10, 1]),
                                        R=np.array([[1]]), compute_RoA=False)
    esl.set_goal(goal)
    rows = run_calls(esl, state_calls(0.01),
                     extra=lambda c, *a: [c.active_controller, c.swingup_time])
    w.write("controller_energy_shaping_lqr.csv", CTRL_HEADER + ["active_controller",
                                                                "swingup_time_s"], rows,
            "EnergyShapingAndLQRController(m 0.57288, l 0.5, b 0.10, cf 0, g 9.81, tl 1.5, k 1, "
            "Q diag(10,1), R 1) as examples/sim_energy_shaping.py; set_goal([pi, 0]); "
            "state after each call")

    dd, loader = load_traj(ILQR_TRAJ)
    oll = OpenLoopAndLQRController(dd, mass=m, length=l, damping=0.10, gravity=g,
                                   torque_limit=2.5)
    oll.set_goal(goal)                      # a no-op in the reference ...
    oll.lqr_controller.set_goal(goal)       # ... so the inner LQR gets its gains here
    oll.init(x0=[0.0, 0.0])
    rows = run_calls(oll, state_calls(0.01),
                     extra=lambda c, *a: [c.active_controller, c.open_loop_controller.counter])
    w.write("controller_open_loop_lqr.csv", CTRL_HEADER + ["active_controller",
                                                           "open_loop_counter_after"], rows,
            "OpenLoopAndLQRController(iLQR trajectory, m 0.57288, l 0.5, b 0.10, g 9.81, tl 2.5); "
            "lqr_controller.set_goal([pi, 0]) called by hand")

    grows = []
    for name, c in (("lqr", lqr), ("energy_shaping_lqr", esl.lqr_controller),
                    ("open_loop_lqr", oll.lqr_controller)):
        K = np.asarray(c.K).reshape(-1)
        S = np.asarray(c.S).reshape(-1)
        grows.append([name, K[0], K[1], S[0], S[1], S[2], S[3]])
    w.write("controller_lqr_gains.csv", ["controller", "K_pos_Nm_per_rad", "K_vel_Nm_s_per_rad",
                                         "S_00", "S_01", "S_10", "S_11"], grows,
            "K and S (continuous ARE) of the three LQR controllers above")


# --------------------------------------------------------------------------------------------
# iLQR-MPC (drake variant in-process, sympy variant in a child with pydrake blocked)
# --------------------------------------------------------------------------------------------

def part_mpc(w, variant):
    import numpy as np
    from simple_pendulum.controllers.ilqr import iLQR_MPC_controller as mod
    actual = "drake" if mod.pydrake_available else "sympy"
    assert actual == variant, (actual, variant)
    m, l = 0.57288, 0.5
    ctrl = mod.iLQRMPCController(mass=m, length=l, damping=0.15, coulomb_friction=0.0,
                                 gravity=9.81, inertia=m * l * l, dt=0.02, n=50, max_iter=1,
                                 break_cost_redu=1e-1, sCu=30.0, sCp=10.0, sCv=1.0, sCen=1.0,
                                 fCp=10.0, fCv=1.0, fCen=80.0, dynamics="runge_kutta", n_x=2)
    ctrl.set_goal(np.array([np.pi, 0.0]))
    np.random.seed(0)
    ctrl.init(x0=np.array([0.0, 0.0]))
    rows = run_calls(ctrl, state_calls(0.02),
                     extra=lambda c, *a: [float(np.asarray(c.u_trj).reshape(-1)[0])])
    w.write(f"controller_ilqr_mpc_{variant}.csv", CTRL_HEADER + ["u_trj0_unclipped_Nm"], rows,
            f"iLQRMPCController ({variant} calculator) as examples/sim_ilqrMPC.py: m 0.57288, "
            "l 0.5, b 0.15, cf 0, g 9.81, I m·l², dt 0.02, n 50, max_iter 1, break 0.1, sCu 30, "
            "sCp 10, sCv 1, sCen 1, fCp 10, fCv 1, fCen 80, RK4, n_x 2, torque_limit default 2.0; "
            "set_goal([pi,0]); np.random.seed(0); init([0,0]); calls in order")


# --------------------------------------------------------------------------------------------
# TVLQR
# --------------------------------------------------------------------------------------------

def part_tvlqr(w):
    import numpy as np
    from simple_pendulum.controllers.tvlqr.tvlqr import TVLQRController
    dd, loader = load_traj(ILQR_TRAJ)
    t_setup = time.perf_counter()
    ctrl = TVLQRController(data_dict=dd, mass=0.57288, length=0.5, damping=0.10, gravity=9.81,
                           torque_limit=2.5)
    ctrl.set_goal([np.pi, 0.0])
    ctrl.init(x0=[0.0, 0.0])
    t_setup = time.perf_counter() - t_setup
    calls = [(k, STATES[k][0], STATES[k][1], TVLQR_TIMES[k]) for k in range(len(STATES))]

    def extra(c, k, p, v, t):
        if t <= c.max_time:
            K = np.asarray(c.tvlqr.K.value(t)).reshape(-1)
            x0 = np.asarray(c.tvlqr.x0.value(t)).reshape(-1)
            return ["tvlqr", x0[0], x0[1], c.tvlqr.u0.value(t), K[0], K[1], c.tvlqr.k0.value(t)]
        K = np.asarray(c.K).reshape(-1)
        return ["ti_lqr", None, None, None, K[0], K[1], None]

    rows = run_calls(ctrl, calls, extra=extra)
    w.write("controller_tvlqr.csv", CTRL_HEADER + ["branch", "x0_pos_rad", "x0_vel_rad_per_s",
                                                   "u0_Nm", "K_pos", "K_vel", "k0_Nm"], rows,
            f"TVLQRController(iLQR trajectory ({loader}), m 0.57288, l 0.5, b 0.10, g 9.81, tl 2.5)"
            " as examples/benchmark_controller.py; set_goal([pi, 0]); init([0, 0])")
    K = np.asarray(ctrl.K).reshape(-1)
    S = np.asarray(ctrl.options.Qf).reshape(-1)
    S0 = np.asarray(ctrl.tvlqr.S.value(ctrl.tvlqr.S.start_time())).reshape(-1)
    w.write("controller_tvlqr_terminal.csv",
            ["t0_s", "tf_s", "K_ti_pos", "K_ti_vel", "Qf_00", "Qf_01", "Qf_10", "Qf_11",
             "S_t0_00", "S_t0_01", "S_t0_10", "S_t0_11"],
            [[ctrl.tvlqr.S.start_time(), ctrl.tvlqr.S.end_time(), K[0], K[1], *S, *S0]],
            "TVLQR time-invariant gain (drake default pendulum at the bottom), Qf = its S, "
            "and S(t0) of the finite-horizon solution")
    print(f"  TVLQR setup (constructor + set_goal) took {t_setup:.3f} s")


# --------------------------------------------------------------------------------------------
# part 3: benchmark
# --------------------------------------------------------------------------------------------

def part_benchmark(w):
    import numpy as np
    import yaml
    from simple_pendulum.analysis.benchmark import benchmarker
    from simple_pendulum.controllers.energy_shaping.energy_shaping_controller import \
        EnergyShapingAndLQRController
    m, l, b, g, cf, tl = 0.57288, 0.5, 0.10, 9.81, 0.0, 2.5
    for iterations in (100, 10):
        ctrl = EnergyShapingAndLQRController(mass=m, length=l, damping=b, coulomb_fric=cf,
                                             gravity=g, torque_limit=tl, Q=np.diag((10, 1)),
                                             R=np.array([[1]]), compute_RoA=False)
        ctrl.set_goal([np.pi, 0])
        ben = benchmarker(dt=0.01, max_time=10.0, integrator="runge_kutta",
                          benchmark_iterations=iterations)
        ben.init_pendulum(mass=m, length=l, inertia=m * l * l, damping=b, coulomb_friction=cf,
                          gravity=g, torque_limit=tl)
        ben.set_controller(ctrl)
        with tempfile.TemporaryDirectory() as td:
            path = os.path.join(td, "benchmark.yml")
            np.random.seed(0)
            t = time.perf_counter()
            ben.benchmark(check_speed=True, check_energy=True, check_time=True,
                          check_smoothness=True, check_consistency=True, check_robustness=True,
                          check_sensitivity=True, check_torque_limit=True, save_path=path)
            t = time.perf_counter() - t
            with open(path) as f:
                res = yaml.safe_load(f)
        print(f"  benchmark {iterations} iterations took {t:.1f} s")
        rows = []
        for key in sorted(res):
            rows.append([key, res[key], 0 if key == "frequency" else 1])
        w.write(f"benchmark_energy_shaping_lqr_seed0_it{iterations}.csv",
                ["criterion", "value", "deterministic"], rows,
                f"benchmarker(dt 0.01, max_time 10, {iterations} iterations) on "
                "EnergyShapingAndLQRController(m 0.57288, l 0.5, b 0.10, cf 0, g 9.81, tl 2.5, "
                "Q diag(10,1), R 1), plant the same, all checks; np.random.seed(0) before "
                "benchmark(); as examples/benchmark_controller.py 'energy_shaping'")


# --------------------------------------------------------------------------------------------
# part 4: iLQR (sympy and drake calculators)
# --------------------------------------------------------------------------------------------

ILQR = dict(mass=0.57288, length=0.5, damping=0.15, gravity=9.81, coulomb_friction=0.0,
            dt=0.01, N=1000, max_iter=100, regu_init=100, break_cost_redu=1e-6,
            sCu=0.1, sCp=0.0, sCv=0.0, sCen=0.0, fCp=1000.0, fCv=1.0, fCen=0.0)


def recording(base, cost_name, backward_name, rollout_name):
    """Subclass of a reference calculator that records values; behaviour is unchanged."""

    class Recording(base):
        def start_recording(self):
            self.rec_costs, self.rec_expected, self.rec_u_init = [], [], None

        def _rec_cost(self, x_trj, u_trj):
            c = getattr(super(Recording, self), cost_name)(x_trj, u_trj)
            self.rec_costs.append(float(c))
            return c

        def _rec_backward(self, x_trj, u_trj, regu):
            out = getattr(super(Recording, self), backward_name)(x_trj, u_trj, regu)
            self.rec_expected.append(float(out[2]))
            return out

        def _rec_rollout(self, u_trj):
            if self.rec_u_init is None:
                self.rec_u_init = u_trj.copy()
            return getattr(super(Recording, self), rollout_name)(u_trj)

    setattr(Recording, cost_name, Recording._rec_cost)
    setattr(Recording, backward_name, Recording._rec_backward)
    setattr(Recording, rollout_name, Recording._rec_rollout)
    return Recording


def part_ilqr(w):
    import numpy as np
    from functools import partial
    from simple_pendulum.trajectory_optimization.ilqr.pendulum import (
        pendulum_discrete_dynamics_rungekutta, pendulum_swingup_stage_cost,
        pendulum_swingup_final_cost)
    from simple_pendulum.trajectory_optimization.ilqr.ilqr_sympy import \
        iLQR_Calculator as SympyCalc
    variants = [("sympy", recording(SympyCalc, "cost_trj", "backward_pass", "rollout"))]
    try:
        from simple_pendulum.trajectory_optimization.ilqr.ilqr import iLQR_Calculator as DrakeCalc
        variants.append(("drake", recording(DrakeCalc, "_cost_trj", "_backward_pass",
                                            "_rollout")))
    except ModuleNotFoundError:
        print("  drake not importable: skipping the drake iLQR variant")
    p = ILQR
    m, l = p["mass"], p["length"]
    goal = np.array([np.pi, 0])
    summary = []
    for name, Calc in variants:
        calc = Calc(n_x=2, n_u=1)
        calc.set_discrete_dynamics(partial(pendulum_discrete_dynamics_rungekutta, dt=p["dt"],
                                           m=m, l=l, b=p["damping"], cf=p["coulomb_friction"],
                                           g=p["gravity"], inertia=m * l * l))
        common = dict(goal=goal, m=m, l=l, b=p["damping"], cf=p["coulomb_friction"],
                      g=p["gravity"])
        calc.set_stage_cost(partial(pendulum_swingup_stage_cost, Cu=p["sCu"], Cp=p["sCp"],
                                    Cv=p["sCv"], Cen=p["sCen"], **common))
        calc.set_final_cost(partial(pendulum_swingup_final_cost, Cp=p["fCp"], Cv=p["fCv"],
                                    Cen=p["fCen"], **common))
        calc.init_derivatives()
        calc.set_start(np.array([0.0, 0.0]))
        calc.start_recording()
        np.random.seed(0)
        t = time.perf_counter()
        X, U, cost_trace, regu_trace, ratio_trace, redu_trace = calc.run_ilqr(
            N=p["N"], init_u_trj=None, init_x_trj=None, max_iter=p["max_iter"],
            regu_init=p["regu_init"], break_cost_redu=p["break_cost_redu"])
        t = time.perf_counter() - t
        n_it = len(redu_trace)
        assert len(calc.rec_costs) == n_it + 1 and len(calc.rec_expected) == n_it
        rows = [[0, None, None, None, None, None, cost_trace[0], regu_trace[0], ratio_trace[0]]]
        for i in range(n_it):
            accepted = redu_trace[i] > 0
            rows.append([i + 1, regu_trace[i], calc.rec_expected[i], calc.rec_costs[i + 1],
                         redu_trace[i], accepted, cost_trace[i + 1], regu_trace[i + 1],
                         ratio_trace[i + 1]])
        w.write(f"ilqr_{name}_iterations.csv",
                ["iteration", "regu_in", "expected_cost_reduction", "trial_cost",
                 "cost_reduction", "accepted", "cost", "regu_out", "redu_ratio"], rows,
                f"{name} iLQR_Calculator.run_ilqr, N 1000, 100 iterations, seed 0 (settings in "
                "the README)")
        N = p["N"]
        u = np.asarray(U).reshape(-1)
        u0 = np.asarray(calc.rec_u_init).reshape(-1)
        times = np.linspace(0, N - 1, N) * p["dt"]
        rows = [[k, times[k], X[k][0], X[k][1], u[k] if k < N - 1 else 0.0,
                 u0[k] if k < N - 1 else 0.0] for k in range(N)]
        w.write(f"ilqr_{name}_trajectory.csv",
                ["k", "time_s", "pos_rad", "vel_rad_per_s", "tau_Nm", "u_init_Nm"], rows,
                f"{name} iLQR final trajectory (x_k, u_k; last row tau 0 as the reference's "
                "trajectory files) and the randn·1e-4 initial guess")
        summary.append([name, n_it, cost_trace[0], cost_trace[-1], X[-1][0], X[-1][1],
                        sum(1 for r in redu_trace if r > 0)])
        print(f"  iLQR {name}: {n_it} iterations, final cost {float(cost_trace[-1])!r}, final "
              f"state [{float(X[-1][0])!r}, {float(X[-1][1])!r}], {t:.1f} s")
    w.write("ilqr_summary.csv", ["variant", "iterations", "initial_cost", "final_cost",
                                 "final_pos_rad", "final_vel_rad_per_s", "accepted_iterations"],
            summary, "summary of the iLQR runs above")


# --------------------------------------------------------------------------------------------
# driver
# --------------------------------------------------------------------------------------------

ALL_PARTS = ["sim", "controllers", "mpc", "tvlqr", "benchmark", "ilqr"]


def child(args, part, python, extra_env=None):
    with tempfile.TemporaryDirectory() as td:
        man = os.path.join(td, "manifest.json")
        cmd = [python, os.path.abspath(__file__), "--reference", args.reference, "--out",
               args.out, "--child", part, "--manifest-out", man]
        if args.allow_mismatch:
            cmd.append("--allow-mismatch")
        env = dict(os.environ, PYTHONDONTWRITEBYTECODE="1", **(extra_env or {}))
        r = subprocess.run(cmd, env=env)
        if r.returncode != 0:
            print(f"  part {part!r} under {python} failed (exit {r.returncode})")
            return []
        with open(man) as f:
            return json.load(f)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--reference", default=os.environ.get("REFERENCE_PYTHON"),
                    help="the reference checkout's software/python directory")
    ap.add_argument("--out", default=HERE)
    ap.add_argument("--parts", default=",".join(ALL_PARTS))
    ap.add_argument("--allow-mismatch", action="store_true")
    ap.add_argument("--legacy-python", default=os.environ.get("LEGACY_PYTHON"))
    ap.add_argument("--child", help=argparse.SUPPRESS)
    ap.add_argument("--manifest-out", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if not args.reference:
        raise SystemExit("give the reference's software/python directory with --reference or "
                         "REFERENCE_PYTHON")
    args.reference = os.path.abspath(os.path.expanduser(args.reference))
    args.out = os.path.abspath(args.out)

    h, n = tree_hash(args.reference)
    if h != EXPECTED_TREE_SHA256:
        msg = (f"reference tree hash {h} ({n} files) != expected {EXPECTED_TREE_SHA256} "
               f"({EXPECTED_TREE_FILES} files)")
        if not args.allow_mismatch:
            raise SystemExit("refusing: " + msg + "  (use --allow-mismatch to run anyway)")
        print("WARNING: " + msg)

    if args.child == "mpc_sympy":
        sys.modules["pydrake"] = None   # the reference then falls back to its sympy calculator
    sys.path.insert(0, args.reference)
    import numpy as np  # noqa: F401  (after the path is set up)

    w = Writer(args.out)
    if args.child:
        {"mpc_drake": lambda: part_mpc(w, "drake"), "mpc_sympy": lambda: part_mpc(w, "sympy"),
         "tvlqr": lambda: part_tvlqr(w)}[args.child]()
        for e in w.files:
            e["tree_sha256"] = h
        with open(args.manifest_out, "w") as f:
            json.dump(w.files, f)
        return

    print(f"reference {args.reference}\n  tree sha256 {h} ({n} files)")
    print("  versions:", versions())
    parts = [p.strip() for p in args.parts.split(",") if p.strip()]
    legacy = os.path.expanduser(args.legacy_python) if args.legacy_python else sys.executable
    extra_files = []
    for part in parts:
        print(f"part {part}")
        if part == "sim":
            part_sim(w)
        elif part == "controllers":
            part_controllers(w)
        elif part == "mpc":
            for variant in ("mpc_drake", "mpc_sympy"):
                extra_files += child(args, variant, legacy)
        elif part == "tvlqr":
            extra_files += child(args, "tvlqr", legacy)
        elif part == "benchmark":
            part_benchmark(w)
        elif part == "ilqr":
            part_ilqr(w)
        else:
            raise SystemExit(f"unknown part {part!r}")
    for e in w.files:
        e["tree_sha256"] = h
    entries = w.files + extra_files

    # MANIFEST.csv: merge with the existing one so that a partial run keeps the other rows
    man_path = os.path.join(args.out, "MANIFEST.csv")
    cols = ["file", "rows", "sha256", "python", "numpy", "scipy", "sympy", "pandas", "pyyaml",
            "drake", "tree_sha256", "inputs"]
    old = {}
    if os.path.exists(man_path):
        with open(man_path, newline="") as f:
            for r in csv.DictReader(f):
                old[r["file"]] = r
    for e in entries:
        old[e["file"]] = {c: str(e.get(c, "")) for c in cols}
    with open(man_path, "w", newline="") as f:
        wr = csv.writer(f, lineterminator="\n")
        wr.writerow(cols)
        for name in sorted(old):
            wr.writerow([old[name].get(c, "") for c in cols])
    print(f"wrote MANIFEST.csv ({len(old)} files)")


if __name__ == "__main__":
    main()
