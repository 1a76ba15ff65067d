#!/usr/bin/env python3
r"""Time the UNMODIFIED reference toolkit for the figures this project compares against.

Upstream: https://github.com/dfki-ric-underactuated-lab/torque_limited_simple_pendulum
(DFKI RIC Underactuated Lab, BSD-3-Clause; see data/reference/LICENSE).  The reference's
`software/python` directory is given by REFERENCE_PYTHON or --reference; its content hash is
checked exactly as data/golden/toolkit/generate.py does (see docs/reproducing.md).

    REFERENCE_PYTHON=<checkout>/software/python \
        ~/.cache/pendulum-refvenv/bin/python data/reference/tools/time_reference.py
    options: --items a,b,c (default: all; --list shows them), --out CSV,
             --quick (fewer runs), --allow-mismatch

Every item runs the reference code itself; an item that cannot run in this interpreter (a
package missing, or the reference failing on these package versions) is printed as SKIPPED
with the reason and not written.  Results are APPENDED to
data/reference/measured/baselines_<date>.csv with the columns
    what, median_s, runs, python, numpy, machine, load_average, date
where `median_s` is the median over `runs` timed repetitions (per call for the controller
rows, per solve / per simulation otherwise) and `load_average` the 1-minute load average read
just before the item.  Timings use time.perf_counter in this process, after imports and set-up.

Controller rows follow the reference benchmarker's speed check (simple_pendulum/analysis/
benchmark.py, check_speed): states pos = U(-pi, pi), vel = U(-2pi, 2pi) from np.random.seed(0),
1000 calls per run, meas_time 0 (TVLQR: U(0, 10) s), benchmark plant parameters
m 0.57288, l 0.5, b 0.10, g 9.81, torque limit 2.5.
"""

import argparse
import csv
import datetime
import hashlib
import math
import os
import platform
import statistics
import sys
import tempfile
import time
import traceback

sys.dont_write_bytecode = True

EXPECTED_TREE_SHA256 = "aa66b4214a786e4fafda0e23d05d03a81114a2227fe0f53442bc512ee47a76b6"
HERE = os.path.dirname(os.path.abspath(__file__))
DATA_REF = os.path.abspath(os.path.join(HERE, ".."))
ILQR_TRAJ = os.path.join(DATA_REF, "trajectories", "ilqr.csv")
URDF = os.path.join(DATA_REF, "urdf", "simplependul_dfki_pino_Modi.urdf")

M, L, B, G, TL = 0.57288, 0.5, 0.10, 9.81, 2.5
QUICK = False


def tree_hash(ref_python):
    entries = []
    root = os.path.join(ref_python, "simple_pendulum")
    for dirpath, dirnames, filenames in os.walk(root):
        dirnames[:] = [d for d in dirnames if d != "__pycache__"]
        for fn in filenames:
            if fn.endswith(".pyc"):
                continue
            full = os.path.join(dirpath, fn)
            rel = os.path.relpath(full, ref_python).replace(os.sep, "/")
            with open(full, "rb") as f:
                entries.append((rel.encode(), hashlib.sha256(f.read()).hexdigest()))
    entries.sort()
    return hashlib.sha256(b"".join(h.encode() + b"  " + r + b"\n" for r, h in entries)).hexdigest()


def loadavg():
    try:
        with open("/proc/loadavg") as f:
            return f.read().split()[0]
    except OSError:
        return "unknown"


def machine():
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{platform.system()} {platform.machine()}, {os.cpu_count()} CPUs, {cpu}"


def dist_version(name):
    try:
        from importlib.metadata import version
        return version(name)
    except Exception:
        return None


def runs(n):
    return max(1, n // 3) if QUICK else n


# --------------------------------------------------------------------------------------------
# controller calls
# --------------------------------------------------------------------------------------------

def random_states(n=1000):
    import numpy as np
    np.random.seed(0)
    pos = np.random.rand(n) * 2 * np.pi - np.pi
    vel = np.random.rand(n) * 4 * np.pi - 2 * np.pi
    return pos, vel


def per_call(ctrl, n_runs, reinit=True, times=None):
    """Median over runs of the mean seconds per get_control_output call (1000 calls a run)."""
    pos, vel = random_states()
    tt = times if times is not None else [0] * len(pos)
    per = []
    for _ in range(n_runs):
        if reinit:
            ctrl.init(x0=[0.0, 0.0])
        t0 = time.perf_counter()
        for i in range(len(pos)):
            ctrl.get_control_output(meas_pos=pos[i], meas_vel=vel[i], meas_tau=0,
                                    meas_time=tt[i])
        per.append((time.perf_counter() - t0) / len(pos))
    return statistics.median(per), n_runs


def item_energy_shaping():
    from simple_pendulum.controllers.energy_shaping.energy_shaping_controller import \
        EnergyShapingController
    c = EnergyShapingController(mass=M, length=L, damping=B, gravity=G, torque_limit=TL, k=1.0)
    c.set_goal([math.pi, 0.0])
    return [("controller call: energy shaping, per call", *per_call(c, runs(15)))]


def item_lqr():
    import numpy as np
    from simple_pendulum.controllers.lqr.lqr_controller import LQRController
    c = LQRController(mass=M, length=L, damping=B, gravity=G, torque_limit=TL,
                      Q=np.diag([10, 1]), R=np.array([[1]]))
    c.set_goal([math.pi, 0.0])
    return [("controller call: LQR, per call", *per_call(c, runs(15)))]


def item_energy_shaping_lqr():
    import numpy as np
    from simple_pendulum.controllers.energy_shaping.energy_shaping_controller import \
        EnergyShapingAndLQRController
    c = EnergyShapingAndLQRController(mass=M, length=L, damping=B, coulomb_fric=0.0, gravity=G,
                                      torque_limit=TL, Q=np.diag((10, 1)), R=np.array([[1]]))
    c.set_goal([math.pi, 0.0])
    return [("controller call: energy shaping + LQR, per call", *per_call(c, runs(15)))]


def item_gravity_compensation():
    from simple_pendulum.controllers.gravity_compensation.gravity_compensation import \
        GravityCompController
    c = GravityCompController({"mass": M, "length": L, "gravity": G})
    return [("controller call: gravity compensation, per call", *per_call(c, runs(15)))]


def load_traj():
    from simple_pendulum.utilities.process_data import load_trajectory
    return load_trajectory(ILQR_TRAJ)


def item_open_loop():
    from simple_pendulum.controllers.open_loop.open_loop import OpenLoopController
    c = OpenLoopController(load_traj())
    c.set_goal([math.pi, 0.0])
    return [("controller call: open loop (iLQR trajectory, 1000 rows), per call",
             *per_call(c, runs(15)))]


def item_pid():
    from simple_pendulum.controllers.pid.pid import PIDController
    c = PIDController(data_dict=load_traj(), Kp=1.0, Ki=1.0, Kd=1.0)
    out = [("controller call: PID (iLQR trajectory, Kp=Ki=Kd=1), first 1000 calls, per call",
            *per_call(c, runs(15)))]
    pos, vel = random_states(10000)
    first, after = [], []
    n_runs = runs(3)
    for _ in range(n_runs):
        c.init(x0=[0.0, 0.0])
        t0 = time.perf_counter()
        for i in range(10000):
            c.get_control_output(meas_pos=pos[i], meas_vel=vel[i], meas_tau=0, meas_time=0)
        first.append((time.perf_counter() - t0) / 10000)
        t0 = time.perf_counter()
        for i in range(1000):
            c.get_control_output(meas_pos=pos[i], meas_vel=vel[i], meas_tau=0, meas_time=0)
        after.append((time.perf_counter() - t0) / 1000)
    out.append(("controller call: PID, mean over the first 10 000 calls, per call",
                statistics.median(first), n_runs))
    out.append(("controller call: PID, calls 10 001-11 000 (after 10 000 calls), per call",
                statistics.median(after), n_runs))
    return out


def item_tvlqr():
    import numpy as np
    from simple_pendulum.controllers.tvlqr.tvlqr import TVLQRController
    dd = load_traj()
    setups = []
    n_runs = runs(5)
    for _ in range(n_runs):
        t0 = time.perf_counter()
        c = TVLQRController(data_dict=dd, mass=M, length=L, damping=B, gravity=G,
                            torque_limit=TL)
        c.set_goal([math.pi, 0.0])
        setups.append(time.perf_counter() - t0)
    np.random.seed(1)
    times = np.random.rand(1000) * 10.0
    drake = dist_version("drake")
    return [(f"TVLQR set-up (constructor + set_goal: finite-horizon LQR on the 10 s iLQR "
             f"trajectory), drake {drake}", statistics.median(setups), n_runs),
            (f"controller call: TVLQR (meas_time U(0, 10) s), drake {drake}, per call",
             *per_call(c, runs(15), times=list(times)))]


def item_ilqr_mpc():
    """Not asked for by default comparisons, but published: iLQR-MPC per call, both variants."""
    import subprocess
    out = []
    for variant in ("drake", "sympy"):
        code = MPC_CHILD.format(ref=REF, block=(variant == "sympy"))
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
        if r.returncode != 0:
            print(f"  iLQR-MPC {variant}: failed: {r.stderr.strip().splitlines()[-1]}")
            continue
        med, n = r.stdout.strip().splitlines()[-1].split()
        out.append((f"controller call: iLQR-MPC (N 50, 1 iteration, n_x 2, {variant} "
                    f"calculator), per call", float(med), int(n)))
    return out


MPC_CHILD = r"""
import sys, time, statistics
sys.dont_write_bytecode = True
if {block}:
    sys.modules["pydrake"] = None
sys.path.insert(0, {ref!r})
import numpy as np
from simple_pendulum.controllers.ilqr.iLQR_MPC_controller import iLQRMPCController
m, l = 0.57288, 0.5
c = iLQRMPCController(mass=m, length=l, damping=0.10, coulomb_friction=0.0, gravity=9.81,
                      inertia=m*l*l, dt=0.02, n=50, max_iter=1, break_cost_redu=1e-1,
                      sCu=30.0, sCp=10.0, sCv=1.0, sCen=1.0, fCp=10.0, fCv=1.0, fCen=80.0,
                      dynamics="runge_kutta", n_x=2)
c.set_goal(np.array([np.pi, 0.0]))
np.random.seed(0)
c.init(x0=np.array([0.0, 0.0]))
np.random.seed(0)
pos = np.random.rand(200)*2*np.pi - np.pi
vel = np.random.rand(200)*4*np.pi - 2*np.pi
per = []
for r in range(5):
    t0 = time.perf_counter()
    for i in range(40*r, 40*r + 40):
        c.get_control_output(meas_pos=pos[i], meas_vel=vel[i], meas_tau=0, meas_time=0)
    per.append((time.perf_counter() - t0) / 40)
print(statistics.median(per), 5)
"""


# --------------------------------------------------------------------------------------------
# simulation
# --------------------------------------------------------------------------------------------

def item_simulation():
    import io
    import contextlib
    import numpy as np
    from simple_pendulum.model.pendulum_plant import PendulumPlant
    from simple_pendulum.simulation.simulation import Simulator
    from simple_pendulum.controllers.energy_shaping.energy_shaping_controller import \
        EnergyShapingAndLQRController
    out = []
    for dt, n_runs in ((0.01, runs(7)), (0.001, runs(5))):
        per = []
        for _ in range(n_runs):
            plant = PendulumPlant(mass=M, length=L, damping=B, gravity=G, coulomb_fric=0.0,
                                  inertia=M * L * L, torque_limit=1.5)
            ctrl = EnergyShapingAndLQRController(mass=M, length=L, damping=B, coulomb_fric=0.0,
                                                 gravity=G, torque_limit=1.5, k=1.0,
                                                 Q=np.diag([10, 1]), R=np.array([[1]]))
            ctrl.set_goal([math.pi, 0.0])
            sim = Simulator(plant=plant)
            buf = io.StringIO()
            with contextlib.redirect_stdout(buf):   # "slower than real time" warnings
                t0 = time.perf_counter()
                T, X, U = sim.simulate(t0=0.0, x0=[0.0, 0.0], tf=10.0, dt=dt, controller=ctrl,
                                       integrator="runge_kutta")
                per.append(time.perf_counter() - t0)
        out.append((f"simulation: 10 s closed loop, energy shaping + LQR (tl 1.5), RK4, dt {dt}"
                    f" ({len(T)} steps), per simulation", statistics.median(per), n_runs))
    return out


# --------------------------------------------------------------------------------------------
# trajectory optimisation
# --------------------------------------------------------------------------------------------

def ilqr_solve(variant, N, damping):
    import numpy as np
    from functools import partial
    from simple_pendulum.trajectory_optimization.ilqr.pendulum import (
        pendulum_discrete_dynamics_rungekutta, pendulum_swingup_stage_cost,
        pendulum_swingup_final_cost)
    if variant == "sympy":
        from simple_pendulum.trajectory_optimization.ilqr.ilqr_sympy import iLQR_Calculator
    else:
        from simple_pendulum.trajectory_optimization.ilqr.ilqr import iLQR_Calculator
    import contextlib
    import io
    calc = iLQR_Calculator(n_x=2, n_u=1)
    calc.set_discrete_dynamics(partial(pendulum_discrete_dynamics_rungekutta, dt=0.01, m=M, l=L,
                                       b=damping, cf=0.0, g=G, inertia=M * L * L))
    goal = np.array([np.pi, 0])
    common = dict(goal=goal, m=M, l=L, b=damping, cf=0.0, g=G)
    calc.set_stage_cost(partial(pendulum_swingup_stage_cost, Cu=0.1, Cp=0.0, Cv=0.0, Cen=0.0,
                                **common))
    calc.set_final_cost(partial(pendulum_swingup_final_cost, Cp=1000.0, Cv=1.0, Cen=0.0,
                                **common))
    with contextlib.redirect_stdout(io.StringIO()):
        calc.init_derivatives()
    calc.set_start(np.array([0.0, 0.0]))
    np.random.seed(0)
    t0 = time.perf_counter()
    X, U, cost, *_ = calc.run_ilqr(N=N, init_u_trj=None, init_x_trj=None, max_iter=100,
                                   regu_init=100, break_cost_redu=1e-6)
    return time.perf_counter() - t0, cost[-1], X[-1]


def item_ilqr():
    out = []
    for variant in ("sympy", "drake"):
        if variant == "drake" and dist_version("drake") is None:
            print("  drake not installed: no drake iLQR")
            continue
        for N, damping, n_runs in ((300, 0.10, runs(3)), (1000, 0.15, 1)):
            per = []
            for _ in range(n_runs):
                t, c, xf = ilqr_solve(variant, N, damping)
                per.append(t)
            tag = f"drake {dist_version('drake')}" if variant == "drake" else \
                f"sympy {dist_version('sympy')}"
            print(f"  iLQR {variant} N {N}: final cost {c:.6f}, final state "
                  f"[{xf[0]:.6f}, {xf[1]:.6f}]")
            out.append((f"Python iLQR ({tag}), N {N}, 100 iterations, b {damping}, dt 0.01 "
                        f"(final cost {c:.6f}), per solve", statistics.median(per), n_runs))
    return out


def item_dircol():
    import contextlib
    import io
    from simple_pendulum.trajectory_optimization.direct_collocation.direct_collocation import \
        DirectCollocationCalculator
    out = []
    for N, n_runs in ((20, runs(3)), (50, runs(3)), (100, 1)):
        per, status, T = [], "success", None
        for _ in range(n_runs):
            dc = DirectCollocationCalculator()
            dc.init_pendulum(mass=M, length=L, damping=B, gravity=G, torque_limit=1.5)
            t0 = time.perf_counter()
            try:
                with contextlib.redirect_stdout(io.StringIO()):
                    xt, dircol, result = dc.compute_trajectory(
                        N=N, min_dt=0.01, max_dt=0.2, start_state=[0.0, 0.0],
                        goal_state=[math.pi, 0.0], control_cost=0.1, pos_cost=0.0,
                        vel_cost=0.0, pos_cost_final=1000.0, vel_cost_final=1.0)
                T = xt.end_time()
            except AssertionError:
                status = "solver reports failure (assert result.is_success())"
            per.append(time.perf_counter() - t0)
        res = f"T = {T:.2f} s" if status == "success" and T is not None else status
        out.append((f"Drake DirectCollocation (drake {dist_version('drake')}), N {N}, "
                    f"0.01 <= h <= 0.2, tl 1.5, as examples/compute_dircol_swingup.py: {res}, "
                    f"per solve", statistics.median(per), n_runs))
    return out


def item_crocoddyl():
    import contextlib
    import io
    import numpy as np
    from simple_pendulum.trajectory_optimization.ddp.boxfddp import boxfddp_calculator
    per, n_runs = [], runs(5)
    with tempfile.TemporaryDirectory() as td:
        for _ in range(n_runs):
            ddp = boxfddp_calculator(urdf_path=URDF, log_dir=td)
            ddp.init_pendulum(mass=M, length=L, inertia=M * L * L, damping=B,
                              coulomb_friction=0.0, torque_limit=2.0)
            with contextlib.redirect_stdout(io.StringIO()):
                t0 = time.perf_counter()
                T, X, U = ddp.compute_trajectory(start_state=np.array([0.0, 0.0]),
                                                 goal_state=np.array([math.pi, 0.0]),
                                                 dt=1e-2, steps=300, running_cost_pos=0.0,
                                                 running_cost_vel=0.0, running_cost_torque=0.1,
                                                 final_cost_pos=1000.0, final_cost_vel=1.0)
                per.append(time.perf_counter() - t0)
        iters = ddp.fddp.iter
        umax = float(np.abs(np.asarray(U)).max())
    return [(f"Crocoddyl FDDP (crocoddyl {dist_version('crocoddyl')}), 300 x 0.01 s, as "
             f"examples/compute_BOXFDDP.py ({iters} iterations, max |u| {umax:.2f} N·m), "
             f"per solve incl. model build", statistics.median(per), n_runs)]


def item_benchmark():
    import contextlib
    import io
    import numpy as np
    from simple_pendulum.analysis.benchmark import benchmarker
    from simple_pendulum.controllers.energy_shaping.energy_shaping_controller import \
        EnergyShapingAndLQRController
    out = []
    for iterations in (10, 100):
        ctrl = EnergyShapingAndLQRController(mass=M, length=L, damping=B, coulomb_fric=0.0,
                                             gravity=G, torque_limit=TL, Q=np.diag((10, 1)),
                                             R=np.array([[1]]))
        ctrl.set_goal([math.pi, 0])
        ben = benchmarker(dt=0.01, max_time=10.0, integrator="runge_kutta",
                          benchmark_iterations=iterations)
        ben.init_pendulum(mass=M, length=L, inertia=M * L * L, damping=B, coulomb_friction=0.0,
                          gravity=G, torque_limit=TL)
        ben.set_controller(ctrl)
        with tempfile.TemporaryDirectory() as td, contextlib.redirect_stdout(io.StringIO()):
            np.random.seed(0)
            t0 = time.perf_counter()
            ben.benchmark(save_path=os.path.join(td, "benchmark.yml"))
            t = time.perf_counter() - t0
        out.append((f"benchmarker, energy shaping + LQR (tl 2.5), all checks, {iterations} "
                    f"iterations, seed 0, per run", t, 1))
    return out


ITEMS = {
    "energy_shaping": item_energy_shaping,
    "lqr": item_lqr,
    "energy_shaping_lqr": item_energy_shaping_lqr,
    "gravity_compensation": item_gravity_compensation,
    "open_loop": item_open_loop,
    "pid": item_pid,
    "tvlqr": item_tvlqr,
    "ilqr_mpc": item_ilqr_mpc,
    "simulation": item_simulation,
    "ilqr": item_ilqr,
    "dircol": item_dircol,
    "crocoddyl": item_crocoddyl,
    "benchmark": item_benchmark,
}
REF = None


def main():
    global QUICK, REF
    ap = argparse.ArgumentParser(description="time the reference toolkit")
    ap.add_argument("--reference", default=os.environ.get("REFERENCE_PYTHON"))
    ap.add_argument("--items", default=",".join(ITEMS))
    ap.add_argument("--out", default=None)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--allow-mismatch", action="store_true")
    ap.add_argument("--list", action="store_true")
    args = ap.parse_args()
    if args.list:
        print("\n".join(ITEMS))
        return
    if not args.reference:
        raise SystemExit("give the reference's software/python with --reference or "
                         "REFERENCE_PYTHON")
    QUICK = args.quick
    REF = os.path.abspath(os.path.expanduser(args.reference))
    h = tree_hash(REF)
    if h != EXPECTED_TREE_SHA256:
        if not args.allow_mismatch:
            raise SystemExit(f"refusing: reference tree hash {h} != {EXPECTED_TREE_SHA256}")
        print(f"WARNING: reference tree hash {h} != {EXPECTED_TREE_SHA256}")
    sys.path.insert(0, REF)
    import numpy as np
    today = datetime.date.today().isoformat()
    out = args.out or os.path.join(DATA_REF, "measured", f"baselines_{today}.csv")
    mach = machine()
    pyv = platform.python_version()
    print(f"python {pyv}, numpy {np.__version__}, scipy {dist_version('scipy')}, "
          f"sympy {dist_version('sympy')}, drake {dist_version('drake')}, "
          f"crocoddyl {dist_version('crocoddyl')}\nmachine: {mach}")
    with open("/proc/loadavg") as f:
        print("load before:", f.read().strip())
    rows = []
    for name in [s.strip() for s in args.items.split(",") if s.strip()]:
        la = loadavg()
        try:
            results = ITEMS[name]()
        except Exception as e:  # the reference (or a package) failed: report, do not record
            last = traceback.format_exception_only(type(e), e)[-1].strip()
            print(f"SKIPPED {name}: {last.splitlines()[0][:200]}")
            continue
        for what, med, n in results:
            print(f"{med:12.6g} s  (median of {n})  {what}")
            rows.append([what, repr(float(med)), n, pyv, np.__version__, mach, la, today])
    with open("/proc/loadavg") as f:
        print("load after:", f.read().strip())
    new = not os.path.exists(out)
    os.makedirs(os.path.dirname(out), exist_ok=True)
    with open(out, "a", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        if new:
            w.writerow(["what", "median_s", "runs", "python", "numpy", "machine",
                        "load_average", "date"])
        w.writerows(rows)
    print(f"appended {len(rows)} rows to {out}")


if __name__ == "__main__":
    main()
