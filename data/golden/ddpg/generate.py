#!/usr/bin/env python3
r"""A DDPG policy fixture and its golden torques, made with numpy alone.

Writes, next to itself:
* fixture.safetensors: a 3→64→64→1 actor with seeded random weights (numpy RandomState(0),
  uniform ±0.4, last layer ±0.3 as the reference's small-init output layer) in the pendulum
  policy checkpoint format (safetensors written by hand: an 8-byte little-endian header length,
  a JSON header with dtype/shape/data_offsets and a "__metadata__" map, then the raw float32
  data), metadata format = pendulum-policy, version 1, algorithm ddpg, state_representation 3;
* fixture2.safetensors: the same for state representation 2 (2→32→32→1);
* forward.csv: the torques of the reference's `ddpg_controller.get_control_output`
  (controllers/ddpg/ddpg_controller.py) for these actors: observation [cos θ, sin θ, clip(θ̇, ±8)]
  (representation 3) or [θ, clip(θ̇, ±20)] (representation 2, θ not wrapped) in float32, Keras's
  Dense layers (relu, relu, tanh), times the torque limit, clipped to it.

    ~/.cache/pendulum-refvenv/bin/python data/golden/ddpg/generate.py
"""
import csv
import json
import os
import struct

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
LIMIT = 2.0


def actor(rng, n_in, hidden):
    u = lambda shape, a: rng.uniform(-a, a, shape).astype(np.float32)
    return {
        "actor.l1.weight": u((hidden, n_in), 0.8), "actor.l1.bias": u((hidden,), 0.4),
        "actor.l2.weight": u((hidden, hidden), 0.4), "actor.l2.bias": u((hidden,), 0.4),
        "actor.mu.weight": u((1, hidden), 0.3), "actor.mu.bias": u((1,), 0.3),
    }


def write_safetensors(path, tensors, metadata):
    header, blobs, offset = {"__metadata__": metadata}, [], 0
    for name in sorted(tensors):
        data = tensors[name].astype("<f4").tobytes()
        header[name] = {"dtype": "F32", "shape": list(tensors[name].shape), "data_offsets": [offset, offset + len(data)]}
        blobs.append(data)
        offset += len(data)
    text = json.dumps(header, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 8)
    with open(path, "wb") as f:
        f.write(struct.pack("<Q", len(text)) + text + b"".join(blobs))


def torque(sd, rep, pos, vel):
    if rep == 3:
        obs = np.array([np.cos(pos), np.sin(pos), np.clip(vel, -8, 8)], dtype=np.float32)
    else:
        obs = np.array([pos, np.clip(vel, -20, 20)], dtype=np.float32)
    h = np.maximum(sd["actor.l1.weight"] @ obs + sd["actor.l1.bias"], 0)
    h = np.maximum(sd["actor.l2.weight"] @ h + sd["actor.l2.bias"], 0)
    a = np.tanh(sd["actor.mu.weight"] @ h + sd["actor.mu.bias"])[0]
    return float(np.clip(a * LIMIT, -LIMIT, LIMIT))


def main():
    rng = np.random.RandomState(0)
    actors = {3: actor(rng, 3, 64), 2: actor(rng, 2, 32)}
    for rep, name in [(3, "fixture.safetensors"), (2, "fixture2.safetensors")]:
        write_safetensors(os.path.join(HERE, name), actors[rep], {
            "format": "pendulum-policy", "version": "1", "algorithm": "ddpg", "state_representation": str(rep),
            "made_by": "data/golden/ddpg/generate.py (random weights, a test fixture)"})
    states = [(0.0, 0.0), (np.pi, 0.0), (0.3, -9.0), (-2.5, 25.0), (7.0, 1.0)]
    states += [(float(p), float(v)) for p, v in zip(rng.uniform(-8, 8, 30), rng.uniform(-25, 25, 30))]
    with open(os.path.join(HERE, "forward.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["state_representation", "pos", "vel", "torque_limit", "torque"])
        for rep in (3, 2):
            for p, v in states:
                w.writerow([rep, repr(p), repr(v), LIMIT, repr(torque(actors[rep], rep, p, v))])


if __name__ == "__main__":
    main()
