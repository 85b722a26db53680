"""movement-primitives' DMP on the reference, gains, basis and goal change that
`cargo run --release --example bench_dmp -- --export DIR` wrote to DIR/dmp.json.

    python peer.py DIR

Checks that the peer's basis is ours, rolls the peer out with the same 1 ms Euler steps and
the same goal change, compares its trajectory with ours (failing loudly beyond the stated
tolerances), times its steps, and prints `peer: <median us/step>` last. The format and the
mapping between the two formulations are in README.md.
"""

import json
import math
import sys
import time
from importlib.metadata import version
from pathlib import Path

import numpy as np
from movement_primitives.dmp import DMP
from movement_primitives.dmp._dmp import DMP_STEP_FUNCTIONS

# Ours in the peer's own formulation (unscaled forcing term, its semi-implicit Euler step):
# the same arithmetic in another order, so the rollouts may differ by rounding alone.
EXACT_TOL_M = 1e-9
# Ours with the thesis's explicit Euler step (eq. 5.5-5.6) against the peer's step: two first
# order schemes of one ODE at dt = 1 ms, O(dt) apart. Measured 6.5e-4 m on this reference
# (amplitude 0.53 m); each is of that order from a 0.1 ms rollout, which the script prints.
SCHEME_TOL_M = 1e-3
# The compiled Euler step when the wheel has it (same results as the Python one, checked below).
STEP_FUNCTION = "euler-cython" if "euler-cython" in DMP_STEP_FUNCTIONS else "euler"
TIMED_ROLLOUTS = 10


def fail(message):
    print(f"peer: error: {message}", file=sys.stderr)
    sys.exit(1)


def rollout(dmp, start, goal, steps, change_step, new_goal, step_function, record=True):
    """Steps the peer from rest at `start`; the goal becomes `new_goal` before step `change_step`."""
    dmp.configure(start_y=start.copy(), goal_y=goal.copy())
    dmp.reset()
    y, yd = start.copy(), np.zeros_like(start)
    out = np.empty((steps + 1, len(start))) if record else None
    if record:
        out[0] = y
    for i in range(steps):
        if i == change_step:
            dmp.configure(goal_y=new_goal.copy())
        y, yd = dmp.step(y, yd, step_function=step_function)
        if record:
            out[i + 1] = y
    return out


def main():
    if len(sys.argv) != 2:
        fail("usage: peer.py DIR (the folder bench_dmp --export wrote)")
    path = Path(sys.argv[1]) / "dmp.json"
    try:
        doc = json.loads(path.read_text())
    except (OSError, ValueError) as e:
        fail(f"cannot read {path}: {e}")

    dt, tau = doc["dt_s"], doc["tau_s"]
    reference = np.array(doc["reference"])
    n = len(reference)
    times = np.arange(n) * dt
    if abs(times[-1] - tau) > 1e-12:
        fail(f"tau {tau} s is not the reference's duration {times[-1]} s")
    steps = doc["steps"]
    change_step = doc["goal_change"]["step"]
    new_goal = np.array(doc["goal_change"]["goal"])
    ours = {name: np.array(r) for name, r in doc["rollouts"].items()}

    # Ours: tau v' = k (g - x) - d v + f(s), tau x' = v. The peer: tau^2 y'' = alpha_y (beta_y (g - y)
    # - tau y') + f(z). The same system with alpha_y = d and alpha_y beta_y = k.
    k, d = doc["stiffness"], doc["damping"]
    dmp = DMP(
        n_dims=3,
        execution_time=tau,
        dt=dt,
        n_weights_per_dim=doc["basis_count"],
        int_dt=dt,
        alpha_y=d,
        beta_y=k / d,
    )
    term = dmp.forcing_term
    if not math.isclose(term.alpha_z, doc["alpha"], rel_tol=1e-12):
        fail(f"the peer's canonical alpha is {term.alpha_z}, ours {doc['alpha']}")
    if not math.isclose(term.overlap, doc["overlap"], rel_tol=1e-12):
        fail(f"the peer's basis overlap is {term.overlap}, ours {doc['overlap']}")
    for name, theirs, mine in [("centres", term.centers, doc["centres"]), ("widths", term.widths, doc["widths"])]:
        mine = np.array(mine)
        rel = np.abs(theirs - mine).max() / np.abs(mine).max()
        if rel > 1e-12:
            fail(f"the peer's basis {name} differ from ours by {rel:.2e} (relative)")
    print(f"peer: movement-primitives {version('movement-primitives')}, numpy {version('numpy')}, {STEP_FUNCTION}")
    print(f"basis: {len(term.centers)} centres and widths equal ours; alpha {term.alpha_z:.6f}, overlap {term.overlap}")

    dmp.imitate(times, reference)
    weights = np.array(doc["weights_unscaled"])
    spread = np.abs(dmp.forcing_term.weights_ - weights).max() / np.abs(weights).max()
    print(f"weights: max |peer - ours| / max |ours| = {spread:.2e} (pinv of the normal equations vs our SVD)")

    start, goal = reference[0], reference[-1]
    peer = rollout(dmp, start, goal, steps, change_step, new_goal, STEP_FUNCTION)
    python_euler = rollout(dmp, start, goal, steps, change_step, new_goal, "euler")
    if np.abs(peer - python_euler).max() > EXACT_TOL_M:
        fail("the peer's compiled Euler step differs from its Python one; the comparison assumes they agree")

    def deviation(a, b, rows=slice(None)):
        return float(np.linalg.norm(a[rows] - b[rows], axis=1).max())

    exact = deviation(ours["semi_implicit_unscaled"], peer)
    print(f"exact: ours in the peer's formulation and step, max deviation {exact:.3e} m (tolerance {EXACT_TOL_M:.0e} m)")
    scheme = deviation(ours["explicit_unscaled"], peer)
    # A finer rollout of the same ODE: the peer integrates each 1 ms step in ten 0.1 ms sub-steps.
    fine_dmp = DMP(
        n_dims=3, execution_time=tau, dt=dt, n_weights_per_dim=doc["basis_count"], int_dt=dt / 10, alpha_y=d, beta_y=k / d
    )
    fine_dmp.imitate(times, reference)
    fine = rollout(fine_dmp, start, goal, steps, change_step, new_goal, STEP_FUNCTION)
    print(
        f"scheme: ours with eq. 5.5-5.6, max deviation {scheme:.3e} m (tolerance {SCHEME_TOL_M:.0e} m); "
        f"from a 0.1 ms rollout: ours {deviation(ours['explicit_unscaled'], fine):.3e} m, peer {deviation(peer, fine):.3e} m"
    )
    thesis = ours["explicit_goal_offset"]
    before = slice(0, change_step + 1)
    after = slice(change_step + 1, None)
    print(
        f"formulation: ours with eq. 5.1's (g - x0) f(s), max deviation {deviation(thesis, peer, before):.3e} m "
        f"before the goal change, {deviation(thesis, peer, after):.3e} m after it (not gated: the peer does not "
        f"stretch its forcing term with the goal)"
    )
    amplitude = float(np.linalg.norm(goal - start))
    miss = float(np.linalg.norm(peer[-1] - new_goal))
    print(f"reference amplitude {amplitude:.3f} m; the peer ends {miss:.3e} m from the moved goal")
    if not exact <= EXACT_TOL_M:
        fail(f"ours in the peer's formulation deviates {exact:.3e} m > {EXACT_TOL_M:.0e} m")
    if not scheme <= SCHEME_TOL_M:
        fail(f"ours with eq. 5.5-5.6 deviates {scheme:.3e} m > {SCHEME_TOL_M:.0e} m")

    # Timing: whole rollouts of the same steps and goal change, nothing recorded, after a warm-up.
    rollout(dmp, start, goal, steps, change_step, new_goal, STEP_FUNCTION, record=False)
    per_step_us = []
    for _ in range(TIMED_ROLLOUTS):
        began = time.perf_counter()
        rollout(dmp, start, goal, steps, change_step, new_goal, STEP_FUNCTION, record=False)
        per_step_us.append((time.perf_counter() - began) * 1e6 / steps)
    per_step_us.sort()
    median = per_step_us[len(per_step_us) // 2]
    print(f"per step: median {median:.3f} us, min {per_step_us[0]:.3f} us over {TIMED_ROLLOUTS} rollouts of {steps} steps")
    print(f"peer: {median:.4f}")


if __name__ == "__main__":
    main()
