#!/usr/bin/env python3
"""Torque step responses of the BLDC brake actuator, as a markdown table (for docs/actuator.md).

Each step: settle at the initial torque for 0.5 s, then hold the final reference for 0.4 s, one
1 ms frame cycle per sample. Measured on the feedback torque (from the sensed pressure: what the
plant receives) and on the physical torque. Times are from the frame at which the new reference
is first applied; 10 % / 90 % crossings are interpolated linearly between frames.

    .venv/bin/python scripts/actuator_step.py [--substep-us 25] [--control-us 50]
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from actuator_node.model import BldcActuator  # noqa: E402
from actuator_node.params import ActuatorParams  # noqa: E402

CYCLE_S = 1e-3
STEPS_NM = ((0.0, 2000.0), (0.0, 5000.0), (0.0, 10000.0), (4600.0, 4800.0), (10000.0, 5000.0), (5000.0, 0.0))


def response(params: ActuatorParams, t0_nm: float, t1_nm: float, pre_s: float = 0.5, post_s: float = 0.4):
    """Feedback samples after the step: y[k] is the feedback returned by the k-th step(t1) call,
    i.e. measured at k*cycle after the new reference was first applied."""
    act = BldcActuator(params, CYCLE_S)
    for _ in range(round(pre_s / CYCLE_S)):
        act.step(t0_nm)
    act.reset_peaks()
    meas, true = [], []
    for _ in range(round(post_s / CYCLE_S) + 1):
        fb = act.step(t1_nm)
        meas.append(fb.torque_nm)
        true.append(fb.torque_true_nm)
    return meas, true, act


def crossing_ms(y, t0, t1, frac):
    """First time (ms, interpolated) at which the response has covered `frac` of the step."""
    d = t1 - t0
    prev = 0.0
    for k, v in enumerate(y):
        s = (v - t0) / d
        if s >= frac:
            if k == 0:
                return 0.0
            return (k - 1 + (frac - prev) / (s - prev)) * CYCLE_S * 1e3
        prev = s
    return math.nan


def metrics(y, t0, t1):
    d = t1 - t0
    t10 = crossing_ms(y, t0, t1, 0.1)
    t90 = crossing_ms(y, t0, t1, 0.9)
    over = max((v - t1) / d for v in y) * 100.0       # beyond the target, in the step's direction
    band = max(0.02 * abs(d), 20.0)
    settle = 0
    for k, v in enumerate(y):
        if abs(v - t1) > band:
            settle = k + 1
    tail = y[-100:]
    ss = sum(tail) / len(tail) - t1
    return t10, t90 - t10, (over if over > 0.0 else 0.0), settle * CYCLE_S * 1e3, ss


def us_per_sim_ms(params: ActuatorParams, sim_s: float = 2.0) -> float:
    act = BldcActuator(params, CYCLE_S)
    n = round(sim_s / CYCLE_S)
    t = time.perf_counter()
    for k in range(n):
        act.step(2000.0 + 2700.0 * min(1.0, k / 1000.0))
    return (time.perf_counter() - t) / (sim_s * 1e3) * 1e6


def ideal_lag_response(t0_nm: float, t1_nm: float, lag_s: float, n: int) -> list[float]:
    """What the ideal actuator with `actuator.ideal_lag_s` returns after the step, sample for sample
    (actuator_node/model.py's discrete first-order lag, one update per frame)."""
    alpha = -math.expm1(-CYCLE_S / lag_s)
    y, out = t0_nm, []
    for _ in range(n):
        y += alpha * (t1_nm - y)
        out.append(y)
    return out


def fitted_lag_s(params: ActuatorParams, steps=((4600.0, 4800.0), (10000.0, 5000.0), (2000.0, 6000.0))) -> float:
    """The ideal actuator's lag closest to the BLDC's in-band steps (the pads already in contact, as
    in antiskid modulation): least squares over the steps' normalised 0.1 s feedback, 0.1 ms grid."""
    best = (math.inf, 0.0)
    curves = [(t0, t1, [(v - t0) / (t1 - t0) for v in response(params, t0, t1, post_s=0.1)[0]]) for t0, t1 in steps]
    for tenth_ms in range(5, 400):
        lag = tenth_ms * 1e-4
        err = sum(sum(((m - t0) / (t1 - t0) - y) ** 2 for m, y in zip(ideal_lag_response(t0, t1, lag, len(c)), c))
                  for t0, t1, c in curves)
        best = min(best, (err, lag))
    return best[1]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--substep-us", type=float, default=None, help="override bldc.substep_s")
    ap.add_argument("--control-us", type=float, default=None, help="override bldc.control_period_s")
    args = ap.parse_args(argv)
    params = ActuatorParams()
    changes = {}
    if args.substep_us is not None:
        changes["substep_s"] = args.substep_us * 1e-6
    if args.control_us is not None:
        changes["control_period_s"] = args.control_us * 1e-6
    if changes:
        params = dataclasses.replace(params, bldc=dataclasses.replace(params.bldc, **changes))
    b = params.bldc
    print(f"BLDC actuator, substep {b.substep_s * 1e6:g} us, control period {b.control_period_s * 1e6:g} us, "
          f"frame {CYCLE_S * 1e3:g} ms; sensor step {b.brake_gain_nm_per_pa * b.sensor_step_pa:.2f} N m\n")
    print("| step (N m) | delay to 10 % (ms) | rise 10-90 % (ms) | overshoot (%) "
          "| settling ±max(2 %, 20 N m) (ms) "
          "| steady-state error (N m) | true torque: rise (ms) / overshoot (%) / s.s. error (N m) "
          "| peak current (A) / voltage (V) |")
    print("|---|---|---|---|---|---|---|---|")
    for t0, t1 in STEPS_NM:
        meas, true, act = response(params, t0, t1)
        d10, rise, over, settle, ss = metrics(meas, t0, t1)
        _, rise_t, over_t, _, ss_t = metrics(true, t0, t1)
        print(f"| {t0:g} → {t1:g} | {d10:.1f} | {rise:.1f} | {over:.2f} | {settle:.0f} | {ss:+.1f} "
              f"| {rise_t:.1f} / {over_t:.2f} / {ss_t:+.1f} "
              f"| {act.peak_current_a:.2f} / {act.peak_voltage_v:.0f} |")
    # ramp tracking: the ABLF-like reference 2 -> 4.7 kN m over 1 s
    act = BldcActuator(params, CYCLE_S)
    for _ in range(500):
        act.step(2000.0)
    errs = []
    for k in range(1000):
        ref = 2000.0 + 2.7 * k
        fb = act.step(ref)
        if k >= 100:
            errs.append(fb.torque_nm - (ref - 2.7))   # feedback at t_k vs the reference held up to t_k
    print(f"\nRamp 2 → 4.7 kN m in 1 s (2.7 kN m/s): feedback minus reference held, after 100 ms: "
          f"mean {sum(errs) / len(errs):+.1f} N m, max |error| {max(map(abs, errs)):.1f} N m.")
    lag = fitted_lag_s(params)
    print(f"First-order lag fitted to the in-band steps (least squares, normalised feedback over 0.1 s): "
          f"actuator.ideal_lag_s = {lag * 1e3:.1f} ms.")
    print(f"Speed: {us_per_sim_ms(params):.1f} µs of wall time per simulated ms "
          f"({sys.implementation.name} {sys.version.split()[0]}).")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
