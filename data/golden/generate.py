"""Golden runs of the reference simulator, transcribed from the DFKI toolkit.

This is a line-by-line transcription (numpy, float64) of
`simple_pendulum/model/pendulum_plant.py` (forward_dynamics, rhs),
`simple_pendulum/simulation/simulation.py` (Simulator.step/simulate, euler and runge_kutta)
and `controllers/gravity_compensation/gravity_compensation.py`, as described in docs/reference.md
(#plant, #simulator, #gravity-compensation; BSD-3, DFKI RIC Underactuated Lab).
Run with numpy 1.26:  python generate.py   (writes the CSV files next to this script).
"""
import math
import os
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))


class PendulumPlant:
    def __init__(self, mass, length, damping, gravity, coulomb_fric, inertia, torque_limit):
        self.m, self.l, self.b, self.g = mass, length, damping, gravity
        self.coulomb_fric = coulomb_fric
        self.inertia = mass * length * length if inertia is None else inertia
        self.torque_limit = torque_limit

    def forward_dynamics(self, state, tau):
        torque = np.clip(tau, -np.asarray(self.torque_limit), np.asarray(self.torque_limit))
        accn = (torque - self.m * self.g * self.l * np.sin(state[0])
                - self.b * state[1] - np.sign(state[1]) * self.coulomb_fric) / self.inertia
        return accn

    def rhs(self, t, state, tau):
        if isinstance(tau, (list, tuple, np.ndarray)):
            torque = tau[0]
        else:
            torque = tau
        accn = self.forward_dynamics(state, torque)
        return np.array([state[1], accn])


class Simulator:
    def __init__(self, plant):
        self.plant = plant

    def set_state(self, time, x):
        self.x = np.copy(x)
        self.t = np.copy(float(time))

    def euler_integrator(self, t, y, dt, tau):
        return self.plant.rhs(t, y, tau)

    def runge_integrator(self, t, y, dt, tau):
        k1 = self.plant.rhs(t, y, tau)
        k2 = self.plant.rhs(t + 0.5 * dt, y + 0.5 * dt * k1, tau)
        k3 = self.plant.rhs(t + 0.5 * dt, y + 0.5 * dt * k2, tau)
        k4 = self.plant.rhs(t + dt, y + dt * k3, tau)
        return (k1 + 2 * (k2 + k3) + k4) / 6.0

    def step(self, tau, dt, integrator):
        if integrator == "runge_kutta":
            self.x += dt * self.runge_integrator(self.t, self.x, dt, tau)
        elif integrator == "euler":
            self.x += dt * self.euler_integrator(self.t, self.x, dt, tau)
        self.t += dt
        self.rec.append((float(self.t), self.x[0], self.x[1], float(np.asarray(tau).reshape(-1)[0])))

    def simulate(self, t0, x0, tf, dt, controller=None, integrator="runge_kutta"):
        self.set_state(t0, x0)
        self.rec = []
        while self.t <= tf:
            if controller is not None:
                _, _, tau = controller(self.x[:1], self.x[1:])
            else:
                tau = np.zeros(1)
            self.step(tau, dt, integrator)
        return self.rec


def gravity_comp(plant):
    def ctrl(pos, vel):
        return 0, 0, plant.m * plant.g * plant.l * math.sin(pos[0])
    return ctrl


def write(name, rows):
    with open(os.path.join(HERE, name), "w") as f:
        f.write("time,pos,vel,torque\n")
        for r in rows:
            f.write(",".join("%.18e" % v for v in r) + "\n")


if __name__ == "__main__":
    ff = PendulumPlant(0.57288, 0.5, 0.10, 9.81, 0.05, None, 2.5)
    write("free_fall_rk4.csv", Simulator(ff).simulate(0.0, np.array([1.0, 0.0]), 5.0, 0.01, None, "runge_kutta"))
    write("free_fall_euler.csv", Simulator(ff).simulate(0.0, np.array([1.0, 0.0]), 5.0, 0.01, None, "euler"))
    gc = PendulumPlant(0.57288, 0.5, 0.10, 9.81, 0.0, None, 2.5)
    write("gravity_compensation_rk4.csv",
          Simulator(gc).simulate(0.0, np.array([1.0, 0.5]), 5.0, 0.01, gravity_comp(gc), "runge_kutta"))
