"""The excitation trajectory of controllers/sysid-excitation.toml (an open-loop torque for system
identification), written to excitation.csv next to this script.

    tau(t) = A * env(t) * ramp(t) * sin(phi(t))                     A = 0.9 N*m, T = 30 s
    phi(t) = 2*pi*f0*(exp(k*t) - 1)/k,  k = ln(f1/f0)/T              exponential chirp 0.2 -> 3 Hz
    env(t) = 0.55 + 0.45*sin(6*pi*t/T - pi/2)                        three swells, 0.1 ... 1
    ramp(t)= min(t/1 s, 1) * min((T - t)/1 s, 1)                     soft start and end

The chirp sweeps through the natural frequency of every shipped pendulum (0.7 Hz) with
frequencies on both sides, so the acceleration and the gravity term are not collinear; the
envelope varies the speed, so viscous and Coulomb friction separate. |tau| <= 0.9 N*m keeps the
trajectory inside every shipped profile's torque limit (1.0 N*m dfki-bench, 2.5 N*m sim); the
motor loop clamps to the profile's limit in any case.

pos and vel are the nominal response of the built-in sim profile's plant (m 0.57288 kg, l 0.5 m,
b 0.1 N*m*s/rad, no Coulomb friction, g 9.81; RK4 at 200 Hz, from rest), so that a motor-side PD
(motor.kp, motor.kd > 0) tracks a plausible motion instead of holding the pendulum at 0. With
the shipped kp = kd = 0 only the torque acts. Peak |pos| 1.26 rad, |vel| 5.7 rad/s on that plant.

Run: python data/sysid/generate_excitation.py  (numpy; writes %.18e like the reference's files)
"""
import os

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
T, AMP, F0, F1 = 30.0, 0.9, 0.2, 3.0
DT_FILE, DT_SIM = 0.01, 0.005


def torque(t):
    k = np.log(F1 / F0) / T
    phase = 2 * np.pi * F0 * (np.exp(k * t) - 1) / k
    env = 0.55 + 0.45 * np.sin(2 * np.pi * t / T * 3 - np.pi / 2)
    ramp = np.clip(t / 1.0, 0, 1) * np.clip((T - t) / 1.0, 0, 1)
    return AMP * env * ramp * np.sin(phase)


def nominal(times):
    m, l, b, g = 0.57288, 0.5, 0.1, 9.81
    inertia = m * l * l

    def f(x, u):
        return np.array([x[1], (u - m * g * l * np.sin(x[0]) - b * x[1]) / inertia])

    x = np.zeros(2)
    states = {}
    steps = int(round(T / DT_SIM))
    per_row = int(round(DT_FILE / DT_SIM))
    for i in range(steps + 1):
        if i % per_row == 0:
            states[i // per_row] = x.copy()
        t = i * DT_SIM
        # torque as the open-loop preset plays it: linear between the file's knots
        u = np.interp(t, times, torque(times))
        k1 = f(x, u)
        k2 = f(x + DT_SIM / 2 * k1, u)
        k3 = f(x + DT_SIM / 2 * k2, u)
        k4 = f(x + DT_SIM * k3, u)
        x = x + DT_SIM / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return np.array([states[k] for k in range(len(times))])


def main():
    times = np.round(np.arange(0, int(round(T / DT_FILE)) + 1) * DT_FILE, 10)
    tau = torque(times)
    x = nominal(times)
    data = np.column_stack([times, x[:, 0], x[:, 1], tau])
    path = os.path.join(HERE, "excitation.csv")
    np.savetxt(path, data, delimiter=",", header="time,pos,vel,torque", comments="", fmt="%.18e")
    print(f"{path}: {len(times)} rows, max |tau| {np.abs(tau).max():.4f} N*m, "
          f"max |pos| {np.abs(x[:, 0]).max():.3f} rad, max |vel| {np.abs(x[:, 1]).max():.3f} rad/s")


if __name__ == "__main__":
    main()
