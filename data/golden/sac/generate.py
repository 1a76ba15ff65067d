#!/usr/bin/env python3
r"""Golden torques of the reference's SAC policy (data/models/sac_model.zip), without torch.

Upstream: https://github.com/dfki-ric-underactuated-lab/torque_limited_simple_pendulum
(DFKI RIC Underactuated Lab, BSD-3-Clause; see data/models/LICENSE).

An independent forward pass: the actor's tensors are read from `policy.pth` inside the SB3
zip with Python's own pickle (only `torch._utils._rebuild_tensor_v2` and `torch.FloatStorage`
are allowed) and numpy, then stable-baselines3's deterministic SAC action
tanh(mu(relu(W2·relu(W1·obs + b1) + b2))) is applied as the reference's `SacController` does:
θ wrapped to [−π, π), θ̇ clipped to ±20 for the observation (float32), the left/right symmetry
(observation and action times sign(θ_wrapped)), the torque limit, and the at-rest kick
(|θ| and |θ̇| < 1e-4 → the full limit). Writes forward.csv next to itself, and heads.csv: the
actor's mean μ and log σ (SB3's log_std head, unclipped) at the symmetric observation, which
is what sampling (tanh(μ + exp(clip(log σ, −20, 2))·ε)) needs.

    ~/.cache/pendulum-refvenv/bin/python data/golden/sac/generate.py
"""
import csv
import io
import os
import pickle
import zipfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
MODEL = os.path.join(HERE, "..", "..", "models", "sac_model.zip")
LIMIT = 1.5


def load_actor(path):
    outer = zipfile.ZipFile(path)
    inner = zipfile.ZipFile(io.BytesIO(outer.read("policy.pth")))
    prefix = inner.namelist()[0].split("/")[0]

    class Unpickler(pickle.Unpickler):
        def find_class(self, mod, name):
            if (mod, name) == ("torch._utils", "_rebuild_tensor_v2"):
                def rebuild(storage, offset, size, stride, requires_grad=False, hooks=None, metadata=None):
                    return np.lib.stride_tricks.as_strided(storage[offset:], shape=size,
                                                           strides=[s * 4 for s in stride]).copy()
                return rebuild
            if (mod, name) == ("torch", "FloatStorage"):
                return "f4"
            if (mod, name) == ("collections", "OrderedDict"):
                import collections
                return collections.OrderedDict
            raise pickle.UnpicklingError(f"{mod}.{name} is not allowed")

        def persistent_load(self, pid):
            return np.frombuffer(inner.read(f"{prefix}/data/{pid[2]}"), dtype="<f4")

    return Unpickler(io.BytesIO(inner.read(f"{prefix}/data.pkl"))).load()


def action(sd, obs):
    h = np.maximum(sd["actor.latent_pi.0.weight"] @ obs + sd["actor.latent_pi.0.bias"], 0)
    h = np.maximum(sd["actor.latent_pi.2.weight"] @ h + sd["actor.latent_pi.2.bias"], 0)
    return float(np.tanh(sd["actor.mu.weight"] @ h + sd["actor.mu.bias"])[0])


def heads(sd, obs):
    h = np.maximum(sd["actor.latent_pi.0.weight"] @ obs + sd["actor.latent_pi.0.bias"], 0)
    h = np.maximum(sd["actor.latent_pi.2.weight"] @ h + sd["actor.latent_pi.2.bias"], 0)
    mu = sd["actor.mu.weight"] @ h + sd["actor.mu.bias"]
    log_std = sd["actor.log_std.weight"] @ h + sd["actor.log_std.bias"]
    return float(mu[0]), float(log_std[0])


def torque(sd, pos, vel):
    wrapped = np.mod(pos + np.pi, 2 * np.pi) - np.pi
    obs = np.array([wrapped, np.clip(vel, -20, 20)], dtype=np.float32)
    sign = np.sign(wrapped)
    a = action(sd, (obs * sign).astype(np.float32)) * sign
    tau = a * LIMIT
    if abs(pos) < 1e-4 and abs(vel) < 1e-4:
        tau = LIMIT
    return float(tau)


def main():
    sd = load_actor(MODEL)
    rng = np.random.RandomState(0)
    states = [(0.0, 0.0), (1e-5, -1e-5), (0.3, 0.0), (-0.3, 0.0), (np.pi, 0.0), (3.0, 1.0), (-3.0, -1.0),
              (2.0, 5.0), (-1.0, 25.0), (7.0, -3.0), (np.pi / 2, -4.0)]
    states += [(float(p), float(v)) for p, v in zip(rng.uniform(-2 * np.pi, 2 * np.pi, 40), rng.uniform(-12, 12, 40))]
    with open(os.path.join(HERE, "forward.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["pos", "vel", "torque_limit", "torque"])
        for p, v in states:
            w.writerow([repr(p), repr(v), LIMIT, repr(torque(sd, p, v))])
    with open(os.path.join(HERE, "heads.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["obs0", "obs1", "mu", "log_std"])
        for p, v in states:
            wrapped = np.mod(p + np.pi, 2 * np.pi) - np.pi
            obs = (np.array([wrapped, np.clip(v, -20, 20)], dtype=np.float32) * np.sign(wrapped)).astype(np.float32)
            mu, ls = heads(sd, obs)
            w.writerow([repr(float(obs[0])), repr(float(obs[1])), repr(mu), repr(ls)])


if __name__ == "__main__":
    main()
