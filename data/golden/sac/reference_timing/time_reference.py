#!/usr/bin/env python3
r"""Time the unmodified reference SacController.get_control_output (torch + stable-baselines3)
and record deterministic outputs of the same policy, for comparison with the Rust port.

    REFERENCE_PYTHON=<checkout>/software/python \
    ~/.cache/pendulum-torchvenv/bin/python data/golden/sac/reference_timing/time_reference.py \
        [--ref-python DIR] [--model ZIP] [--reps 5] [--calls 2000] [--out DIR]

Writes timing.json and outputs.csv next to itself (or into --out).
The reference package is imported as is (PYTHONPATH-style sys.path insert); nothing is stubbed.
"""
import argparse
import csv
import datetime
import hashlib
import json
import os
import platform
import statistics
import subprocess
import sys
import time
import warnings

HERE = os.path.dirname(os.path.abspath(__file__))
# the reference checkout's software/python (as the other reference scripts: REFERENCE_PYTHON)
DEF_REF = os.environ.get("REFERENCE_PYTHON", "")
# the reference's model, as copied into this repository (data/models/sac_model.zip)
DEF_MODEL = os.path.normpath(os.path.join(HERE, "..", "..", "..", "models", "sac_model.zip"))
LIMIT = 1.5

# 20 states (theta [rad], omega [rad/s]): the 11 hand-picked ones of ../forward.csv, two more
# edge cases (theta exactly 0 with nonzero omega -> sign 0; theta = -pi), and the first 7 seeded
# random states of ../forward.csv (RandomState(0), uniform(-2pi, 2pi) / uniform(-12, 12)).
STATES = [
    (0.0, 0.0), (1e-05, -1e-05), (0.3, 0.0), (-0.3, 0.0), (3.141592653589793, 0.0),
    (3.0, 1.0), (-3.0, -1.0), (2.0, 5.0), (-1.0, 25.0), (7.0, -3.0),
    (1.5707963267948966, -4.0),
    (0.0, 3.0), (-3.141592653589793, 2.0),
    (0.6134085813362402, -3.3718103862291358), (2.7041493301049417, -1.511233108815805),
    (1.2913626692990459, 4.743148702254356), (0.5640187118911104, -10.554588680897524),
    (-0.9593820861349425, 4.002401170696025), (1.8333594952488212, 4.095308870835826),
    (-0.7843022343487078, -6.950818534227818),
]


def symmetric_obs(ctrl, pos, vel):
    """Exactly the observation get_control_output feeds to predict, and the sign it uses."""
    import numpy as np
    pos = float(np.squeeze(pos))
    vel = float(np.squeeze(vel))
    meas_pos_mod = np.mod(pos + np.pi, 2 * np.pi) - np.pi
    observation = ctrl.get_observation([meas_pos_mod, vel])
    sign = np.sign(meas_pos_mod) if ctrl.use_symmetry else 1.0
    if ctrl.use_symmetry:
        observation[0] *= np.sign(meas_pos_mod)
        observation[1] *= np.sign(meas_pos_mod)
    return observation, sign


def control_deterministic(ctrl, meas_pos, meas_vel):
    """Copy of SacController.get_control_output with predict(..., deterministic=True)."""
    import numpy as np
    pos = float(np.squeeze(meas_pos))
    vel = float(np.squeeze(meas_vel))
    meas_pos_mod = np.mod(pos + np.pi, 2 * np.pi) - np.pi
    observation = ctrl.get_observation([meas_pos_mod, vel])
    if ctrl.use_symmetry:
        observation[0] *= np.sign(meas_pos_mod)
        observation[1] *= np.sign(meas_pos_mod)
        des_tau, _ = ctrl.model.predict(observation, deterministic=True)
        des_tau *= np.sign(meas_pos_mod)
    else:
        des_tau, _ = ctrl.model.predict(observation, deterministic=True)
    des_tau *= ctrl.torque_limit
    if np.abs(meas_pos) < 1e-4 and np.abs(meas_vel) < 1e-4:
        des_tau = ctrl.torque_limit
    return float(np.asarray(des_tau).reshape(-1)[0])


def time_calls(fn, args, reps):
    """Per-rep total ns and per-call ns for fn(*a) over args, reps times."""
    per_rep_us, per_call_ns = [], []
    for _ in range(reps):
        t_rep = time.perf_counter_ns()
        for a in args:
            t0 = time.perf_counter_ns()
            fn(*a)
            per_call_ns.append(time.perf_counter_ns() - t0)
        per_rep_us.append((time.perf_counter_ns() - t_rep) / 1e3 / len(args))
    med_rep = statistics.median(per_rep_us)
    return {
        "median_us_per_call": med_rep,           # median over reps of (rep wall time / calls)
        "per_rep_mean_us": per_rep_us,
        "median_single_call_us": statistics.median(per_call_ns) / 1e3,
        "p10_single_call_us": sorted(per_call_ns)[len(per_call_ns) // 10] / 1e3,
        "p90_single_call_us": sorted(per_call_ns)[9 * len(per_call_ns) // 10] / 1e3,
        "min_single_call_us": min(per_call_ns) / 1e3,
        "frequency_khz": 1e3 / med_rep,
    }


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ref-python", default=DEF_REF)
    ap.add_argument("--model", default=DEF_MODEL)
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--calls", type=int, default=2000)
    ap.add_argument("--out", default=HERE)
    args = ap.parse_args()
    if not args.ref_python:
        ap.error("the reference's software/python directory: --ref-python DIR or REFERENCE_PYTHON=DIR")

    sys.path.insert(0, args.ref_python)
    import numpy as np
    import torch
    import stable_baselines3
    with warnings.catch_warnings(record=True) as load_warnings:
        warnings.simplefilter("always")
        from simple_pendulum.controllers.sac.sac_controller import SacController
        t0 = time.perf_counter()
        ctrl = SacController(args.model, torque_limit=LIMIT, use_symmetry=True, state_representation=2)
        construct_s = time.perf_counter() - t0
    model = ctrl.model
    default_threads = torch.get_num_threads()

    rng = np.random.default_rng(0)
    thetas = rng.uniform(-3.0, 3.0, args.calls)
    omegas = rng.uniform(-8.0, 8.0, args.calls)
    state_args = [(float(p), float(v)) for p, v in zip(thetas, omegas)]
    obs_args = [(symmetric_obs(ctrl, p, v)[0],) for p, v in state_args]
    tensor_args = [(torch.as_tensor(o[0]).reshape(1, -1),) for o in obs_args]

    def gco(p, v):
        return ctrl.get_control_output(p, v)

    def pred(o):
        return model.predict(o, deterministic=True)

    def pred_stoch(o):
        return model.predict(o)

    def actor_fwd(t):
        with torch.no_grad():
            return model.actor(t, deterministic=True)

    results = {}
    warnings.simplefilter("ignore")  # float() of a 1-element array warns on every call (numpy>=1.25)
    for label, nthreads in (("threads_1", 1), ("threads_default", default_threads)):
        torch.set_num_threads(nthreads)
        for fn, a in ((gco, state_args), (pred, obs_args), (actor_fwd, tensor_args)):
            for x in a[:300]:
                fn(*x)  # warm-up
        la0 = os.getloadavg()
        results[label] = {
            "torch_num_threads": torch.get_num_threads(),
            "get_control_output": time_calls(gco, state_args, args.reps),
            "predict_deterministic": time_calls(pred, obs_args, args.reps),
            "predict_stochastic": time_calls(pred_stoch, obs_args, args.reps),
            "actor_forward_no_grad": time_calls(actor_fwd, tensor_args, args.reps),
            "loadavg_before": la0,
            "loadavg_after": os.getloadavg(),
        }
    torch.set_num_threads(default_threads)

    # Sanity: the deterministic copy equals the real method when sampling is seeded identically?
    # (The real method samples, so compare its stochastic path against our copy with the same seed.)
    check = []
    for p, v in STATES:
        torch.manual_seed(123)
        real = ctrl.get_control_output(p, v)[2]
        torch.manual_seed(123)
        o, s = symmetric_obs(ctrl, p, v)
        a, _ = model.predict(o)
        a = a.copy()
        a *= s
        a *= LIMIT
        mine = LIMIT if (abs(p) < 1e-4 and abs(v) < 1e-4) else float(a[0])
        check.append(real == mine)

    rows = []
    for p, v in STATES:
        o, s = symmetric_obs(ctrl, p, v)
        tau = control_deterministic(ctrl, p, v)
        pred_a, _ = model.predict(o, deterministic=True)
        with torch.no_grad():
            mean, log_std, _ = model.actor.get_action_dist_params(torch.as_tensor(o).reshape(1, -1))
        rows.append({
            "theta_rad": repr(p), "omega_rad_s": repr(v),
            "torque_nm_deterministic": repr(tau),
            "mean_action": repr(float(torch.tanh(mean)[0, 0])),
            "log_std": repr(float(log_std[0, 0])),
            "mu_pre_tanh": repr(float(mean[0, 0])),
            "obs_theta": repr(float(o[0])), "obs_omega": repr(float(o[1])),
            "sym_sign": repr(float(s)),
            "predict_action": repr(float(pred_a[0])),
        })

    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "outputs.csv"), "w", newline="") as f:
        f.write("# obs fed to the net = float32([wrap(theta)*s, clip(omega,-20,20)*s]), "
                "wrap(theta) = mod(theta+pi, 2pi)-pi, s = sign(wrap(theta)) (0 at wrap 0); "
                "mean_action = tanh(mu(obs)) and log_std = clamp(log_std(obs), -20, 2) are for that obs "
                "(before multiplying by s); torque_nm_deterministic = float32(predict(obs,det)*s*1.5), "
                "or 1.5 if |theta|,|omega| < 1e-4; predict_action = SB3 unscale_action(tanh(mu)) in float32\n")
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)

    def cmd(c):
        try:
            return subprocess.run(c, capture_output=True, text=True, shell=True).stdout.strip()
        except Exception as e:  # noqa: BLE001
            return str(e)

    import gymnasium
    try:
        import gym
        gym_v = gym.__version__
    except Exception:  # noqa: BLE001
        gym_v = None
    with open(args.model, "rb") as f:
        sha = hashlib.sha256(f.read()).hexdigest()
    info = {
        "date_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "machine": {
            "lscpu_model_name": cmd("lscpu | sed -n 's/^Model name:[ ]*//p'"),
            "nproc": cmd("nproc"),
            "platform": platform.platform(),
            "env_OPENBLAS_CORETYPE": os.environ.get("OPENBLAS_CORETYPE"),
            "env_OMP_NUM_THREADS": os.environ.get("OMP_NUM_THREADS"),
        },
        "versions": {
            "python": platform.python_version(), "torch": torch.__version__,
            "stable_baselines3": stable_baselines3.__version__, "numpy": np.__version__,
            "gymnasium": gymnasium.__version__, "gym": gym_v,
            "model_saved_with_sb3": cmd(f"unzip -p '{args.model}' _stable_baselines3_version"),
        },
        "model": args.model, "model_sha256": sha,
        "controller": {"torque_limit": LIMIT, "use_symmetry": True, "state_representation": 2},
        "construct_seconds": construct_s,
        "load_warnings": sorted({str(w.message).splitlines()[0][:200] for w in load_warnings}),
        "n_calls": args.calls, "reps": args.reps,
        "states": "numpy default_rng(0): theta = uniform(-3,3,n), then omega = uniform(-8,8,n)",
        "timer": "time.perf_counter_ns; median_us_per_call = median over reps of rep_wall_ns/n_calls/1e3",
        "notes": [
            "get_control_output calls model.predict(obs) with deterministic=False (SB3 default): the "
            "reference controller samples a tanh-squashed Gaussian action every call.",
            "predict and actor forward are timed on the precomputed symmetric observations "
            "(numpy float32 (2,) for predict, torch float32 (1,2) for the actor).",
            "the deterministic copy of get_control_output matches the real one bit-for-bit on "
            "the sampled path with equal torch seeds: %s" % all(check),
        ],
        "default_threads": default_threads,
        "results": results,
    }
    with open(os.path.join(args.out, "timing.json"), "w") as f:
        json.dump(info, f, indent=2)
    for k, r in results.items():
        print(k, {n: round(r[n]["median_us_per_call"], 2) for n in r if isinstance(r[n], dict)})
    print("copy matches real:", all(check))


if __name__ == "__main__":
    main()
