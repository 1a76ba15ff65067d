"""Golden outputs of the reference toolkit's filters and system identification, computed with scipy.

The calls are those of the DFKI toolkit (BSD-3, DFKI RIC Underactuated Lab, see
../../reference/LICENSE):

* utilities/filters/butterworth.py   data_filter: b, a = signal.butter(order, cutoff); signal.filtfilt(b, a, x)
* utilities/filters/low_pass.py      online_filter: y[i] = alpha*x[i] + (1 - alpha)*y[i-1], y[-1] = 0
                                     (the file's own line raises; this is what it means: signal.lfilter)
* utilities/filters/running_mean.py  data_filter (cumsum differences, the "valid" form),
                                     data_filter_realtime_1 (mean of the last `window` samples)
* controllers/motor_control_loop.py  np.mean(meas_vel[max(0, i-10):i]) (the previous samples; 0 at i = 0)
* utilities/filters/savitzky_golay.py savgol_filter(x, window, degree, mode='nearest')
* utilities/filters/fast_fourier_transform.py  scipy_fft (rfft, keep w**2 >= max/smooth_freq, irfft)
                                     and fast_fourier_transform (np.fft.fft, keep PSD = |X|^2/n > bound)
* model/system_identification.py     filter_data + analyse_plant (np.gradient, the Butterworth chain,
                                     optimize.least_squares with the bounds)

Run from anywhere with numpy 2 / scipy 1.17 (the project's reference venv):
    ~/.cache/pendulum-refvenv/bin/python data/golden/filters/generate.py
It reads ../../reference/system_identification/data_measured.csv and writes, next to itself,
inputs.csv (the input signals) and outputs.json (every case: method, parameters, input column,
expected output). Deterministic: the synthetic signals use numpy's seeded legacy generator.
"""
import json
import os

import numpy as np
import scipy
from scipy import optimize, signal
from scipy.fftpack import irfft, rfft

HERE = os.path.dirname(os.path.abspath(__file__))
MEASURED = os.path.join(HERE, "..", "..", "reference", "system_identification", "data_measured.csv")


def inputs():
    d = np.loadtxt(MEASURED, skiprows=1, delimiter=",")
    t, pos, vel, tau = d.T[:4]
    n = len(t)
    rng = np.random.RandomState(7)
    ts = np.arange(n) * 0.005
    sine = np.sin(2 * np.pi * 0.7 * ts) + 0.3 * np.sin(2 * np.pi * 9.0 * ts) + 0.05 * rng.randn(n)
    step = np.where(ts > 1.0, 1.0, 0.0) + 0.01 * rng.randn(n)
    odd = sine[: n - 1]  # odd length, for the FFT's packing
    cols = {"time": t, "pos": pos, "vel": vel, "torque": tau, "sine": sine, "step": step}
    return cols, odd


def scipy_fft(x, smooth_freq):
    w = rfft(x)
    spectrum = w**2
    cutoff_idx = spectrum < (spectrum.max() / smooth_freq)
    w2 = w.copy()
    w2[cutoff_idx] = 0
    return irfft(w2), float(np.min(np.abs(spectrum - spectrum.max() / smooth_freq)) / spectrum.max())


def psd_fft(x, bound):
    n = len(x)
    xh = np.fft.fft(x, n)
    psd = np.real(xh * np.conj(xh) / n)
    keep = psd > bound
    return np.real(np.fft.ifft(xh * keep)), float(np.min(np.abs(psd - bound)) / bound)


def running_mean_valid(x, N):
    cumsum = np.cumsum(np.insert(x, 0, 0))
    return (cumsum[N:] - cumsum[:-N]) / float(N)


def running_mean_realtime(x, window):
    buf, out = [], []
    for v in x:
        buf.append(v)
        if len(buf) > window:
            del buf[0]
        out.append(np.mean(buf))
    return np.array(out)


def running_mean_previous(x, window):
    return np.array([np.mean(x[max(0, i - window):i]) if i > 0 else 0.0 for i in range(len(x))])


def sysid(t, pos, vel, tau):
    def bf(x, order, cutoff):
        b, a = signal.butter(order, cutoff)
        return signal.filtfilt(b, a, x)

    vel_butter = bf(vel, 3, 0.2)
    ref_vel = np.gradient(pos, t)
    ref_acc = bf(np.gradient(vel_butter, t), 3, 0.1)
    ref_trq = bf(tau, 3, 0.1)
    g = 9.81
    phi = np.column_stack([ref_acc, np.sin(pos) * g, ref_vel, np.arctan(100.0 * ref_vel), np.ones_like(t)])
    bounds = ([0.0, -np.inf, 0.0, 0.0, -1.0000000011], [np.inf, np.inf, np.inf, np.inf, 1.000000001])
    res = optimize.least_squares(lambda p: ref_trq - phi.dot(p), x0=[0.0, 1.0, 0.0, 0.0, 0.0],
                                 max_nfev=100000, bounds=bounds)
    return {
        "vel_butter": vel_butter.tolist(),
        "ref_vel": ref_vel.tolist(),
        "ref_acc": ref_acc.tolist(),
        "ref_trq": ref_trq.tolist(),
        "params": res.x.tolist(),
        "param_names": ["J", "m*cx", "Fv", "Fc", "offset"],
        "est_trq": phi.dot(res.x).tolist(),
    }


def main():
    cols, odd = inputs()
    cases = []

    def case(name, method, params, column, output, **extra):
        cases.append({"name": name, "method": method, "params": params, "input": column,
                      "output": np.asarray(output, dtype=float).tolist(), **extra})

    coefficients = []
    for order in range(1, 9):
        for cutoff in (0.02, 0.05, 0.1, 0.2, 0.5, 0.8, 0.95):
            b, a = signal.butter(order, cutoff)
            coefficients.append({"order": order, "cutoff": cutoff, "b": b.tolist(), "a": a.tolist(),
                                 "zi": signal.lfilter_zi(b, a).tolist()})

    butter_cases = [("vel", 3, 0.2), ("vel", 3, 0.1), ("torque", 3, 0.1), ("step", 3, 0.2), ("step", 8, 0.4)]
    butter_cases += [("sine", o, w) for o, w in ((3, 0.5), (1, 0.3), (2, 0.05), (5, 0.25), (8, 0.4))]
    for column, order, cutoff in butter_cases:
        b, a = signal.butter(order, cutoff)
        case(f"butterworth_{column}_o{order}_w{cutoff}", "butterworth", {"order": order, "cutoff": cutoff},
             column, signal.filtfilt(b, a, cols[column]))
    # the shortest input filtfilt accepts: padlen + 1 samples
    b, a = signal.butter(3, 0.2)
    case("butterworth_short_o3", "butterworth", {"order": 3, "cutoff": 0.2}, "sine[:13]",
         signal.filtfilt(b, a, cols["sine"][:13]))

    for column in ("vel", "sine"):
        for alpha in (0.05, 0.3, 1.0):
            case(f"lowpass_{column}_a{alpha}", "lowpass", {"alpha": alpha}, column,
                 signal.lfilter([alpha], [1.0, alpha - 1.0], cols[column]))
        for window in ((1, 10, 25) if column == "vel" else (2, 10)):
            case(f"moving_average_valid_{column}_n{window}", "moving_average",
                 {"window": window, "form": "valid"}, column, running_mean_valid(cols[column], window))
            case(f"moving_average_realtime_{column}_n{window}", "moving_average",
                 {"window": window, "form": "realtime"}, column, running_mean_realtime(cols[column], window))
            case(f"moving_average_previous_{column}_n{window}", "moving_average",
                 {"window": window, "form": "previous"}, column, running_mean_previous(cols[column], window))
        for window, degree in (((5, 2), (31, 3), (51, 5)) if column == "vel" else ((11, 3), (21, 0), (7, 6))):
            case(f"savgol_{column}_w{window}_p{degree}", "savgol", {"window": window, "polyorder": degree},
                 column, signal.savgol_filter(cols[column], window, degree, mode="nearest"))

    for column, smooth in (("vel", 200.0), ("vel", 50.0), ("torque", 50.0), ("sine", 100.0)):
        y, margin = scipy_fft(cols[column], smooth)
        case(f"fft_{column}_s{smooth}", "fft", {"smooth_freq": smooth}, column, y, margin=margin)
    y, margin = scipy_fft(odd, 100.0)
    case("fft_sine_odd_s100", "fft", {"smooth_freq": 100.0}, "sine[:-1]", y, margin=margin)
    for column, bound in (("pos", 30.0), ("vel", 100.0), ("torque", 300.0), ("sine", 1.0)):
        y, margin = psd_fft(cols[column], bound)
        case(f"psd_{column}_b{bound}", "psd", {"psd_min": bound}, column, y, margin=margin)
    y, margin = psd_fft(odd, 1.0)
    case("psd_sine_odd_b1", "psd", {"psd_min": 1.0}, "sine[:-1]", y, margin=margin)

    case("gradient_pos", "gradient", {}, "pos", np.gradient(cols["pos"], cols["time"]))

    with open(os.path.join(HERE, "inputs.csv"), "w") as f:
        names = list(cols)
        f.write(",".join(names) + "\n")
        np.savetxt(f, np.column_stack([cols[k] for k in names]), delimiter=",", fmt="%.18e")
    out = {
        "generated_by": "data/golden/filters/generate.py",
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "butter": coefficients,
        "cases": cases,
        "sysid": sysid(cols["time"], cols["pos"], cols["vel"], cols["torque"]),
    }
    with open(os.path.join(HERE, "outputs.json"), "w") as f:
        json.dump(out, f, separators=(",", ":"))
        f.write("\n")
    worst = min((c["margin"] for c in cases if "margin" in c), default=1.0)
    print(f"{len(cases)} cases, {len(coefficients)} coefficient sets; smallest FFT threshold margin {worst:.2e}")


if __name__ == "__main__":
    main()
