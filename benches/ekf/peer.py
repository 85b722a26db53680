"""filterpy's ExtendedKalmanFilter on the sequence that examples/bench_ekf.rs exported.

    python peer.py DIR

Reads DIR/ekf.json (format: README.md), runs the same circle model (thesis eq. 5.14, the same
Jacobian formula, the same F, u, Q and R at every step), checks every estimate against ours
and exits non-zero when any differs by more than 1e-9, then times its own steps. The last line
is `filterpy: <median us/update>`.
"""

import json
import math
import statistics
import sys
import time

import numpy as np
from filterpy.kalman import ExtendedKalmanFilter

TOLERANCE = 1e-9
REPEATS = 21


def hx(x):
    """Eq. 5.14: p1 takes +asin (the larger bearing), p2 -asin."""
    xc, yc, rc = x[0, 0], x[1, 0], x[2, 0]
    rho2 = xc * xc + yc * yc
    d = math.sqrt(rho2 - rc * rc)
    centre = math.atan2(yc, xc)
    half = math.asin(rc / math.sqrt(rho2))
    return np.array([[d], [centre + half], [d], [centre - half]])


def jacobian(x):
    """dd = (x, y, -r)/d, d atan2 = (-y, x, 0)/rho^2, d asin(r/rho) = (-r x, -r y, rho^2)/(rho^2 d)."""
    xc, yc, rc = x[0, 0], x[1, 0], x[2, 0]
    rho2 = xc * xc + yc * yc
    d = math.sqrt(rho2 - rc * rc)
    bx, by = -yc / rho2, xc / rho2
    ax, ay, ar = -rc * xc / (rho2 * d), -rc * yc / (rho2 * d), 1.0 / d
    return np.array([
        [xc / d, yc / d, -rc / d],
        [bx + ax, by + ay, ar],
        [xc / d, yc / d, -rc / d],
        [bx - ax, by - ay, -ar],
    ])


def wrap(a):
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def residual(z, h):
    y = z - h
    y[1, 0] = wrap(y[1, 0])
    y[3, 0] = wrap(y[3, 0])
    return y


def load(path):
    with open(path) as f:
        doc = json.load(f)
    steps = [
        {
            "F": np.array(s["F"], dtype=float),
            "u": np.array(s["u"], dtype=float).reshape(3, 1),
            "Q": np.array(s["Q"], dtype=float),
            "z": np.array(s["z"], dtype=float).reshape(4, 1),
            "R": np.array(s["R"], dtype=float),
            "x": np.array(s["x"], dtype=float).reshape(3, 1),
            "P": np.array(s["P"], dtype=float),
        }
        for s in doc["steps"]
    ]
    prior = (np.array(doc["prior"]["x"], dtype=float).reshape(3, 1), np.array(doc["prior"]["P"], dtype=float))
    return prior, steps


def run(prior, steps, estimates=None):
    kf = ExtendedKalmanFilter(dim_x=3, dim_z=4)
    kf.x = prior[0].copy()
    kf.P = prior[1].copy()
    # The prediction is x <- F x + B u with B = I: u carries the shift of the sensor frame.
    kf.B = np.eye(3)
    for s in steps:
        kf.F = s["F"]
        kf.Q = s["Q"]
        kf.predict(u=s["u"])
        kf.update(s["z"], jacobian, hx, R=s["R"], residual=residual)
        if estimates is not None:
            estimates.append((kf.x.copy(), kf.P.copy()))
    return kf


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: peer.py DIR")
    prior, steps = load(f"{sys.argv[1]}/ekf.json")
    if not steps:
        sys.exit("peer: error: the sequence has no steps")
    estimates = []
    run(prior, steps, estimates)
    worst_x, worst_p, worst_step = 0.0, 0.0, 0
    for k, (s, (x, p)) in enumerate(zip(steps, estimates)):
        dx = float(np.max(np.abs(x - s["x"])))
        # P's entries are variances (1e-8 m^2 and below): compare relative to its largest entry.
        dp = float(np.max(np.abs(p - s["P"])) / np.max(np.abs(s["P"])))
        if max(dx, dp) > max(worst_x, worst_p):
            worst_step = k
        worst_x, worst_p = max(worst_x, dx), max(worst_p, dp)
    print(f"agreement over {len(steps)} steps: max |x - ours| {worst_x:.3e} m, "
          f"max |P - ours| / max|P| {worst_p:.3e} (worst at step {worst_step})")
    if not (worst_x <= TOLERANCE and worst_p <= TOLERANCE):
        sys.exit(f"peer: error: filterpy and ours disagree by more than {TOLERANCE:g} "
                 f"(x {worst_x:.3e}, P {worst_p:.3e}) at step {worst_step}")
    run(prior, steps)
    per_step_us = []
    for _ in range(REPEATS):
        began = time.perf_counter()
        run(prior, steps)
        per_step_us.append((time.perf_counter() - began) * 1e6 / len(steps))
    median = statistics.median(per_step_us)
    print(f"per step (predict + update): median {median:.3f} us, min {min(per_step_us):.3f} us "
          f"over {REPEATS} runs of {len(steps)} steps (numpy {np.__version__})")
    print(f"filterpy: {median:.4f}")


if __name__ == "__main__":
    main()
