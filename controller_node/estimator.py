"""Online estimate of the optimal slip: extremum seeking on the friction measured from deceleration.

No controller on an aircraft is told lambda*. This one finds it as extremum seeking does
(K. B. Ariyur and M. Krstic, *Real-Time Optimization by Extremum-Seeking Control*, Wiley 2003;
for ABS, C. Zhang and R. Ordonez, "Numerical optimization-based extremum seeking control with
application to ABS design", IEEE Trans. Automatic Control 52(3), 2007): it moves its slip
target along the measured friction curve until the curve's slope is `target_slope`.

- **mu, measured.** The aircraft's deceleration dV/dt, from the measured V, gives mu through
  eqs. (1) and (4) (`dynamics.friction_from_accel`) with the controller's model copy of the
  aircraft and its aerodynamics. No brake torque is needed.
- **Its slope.** A small dither on the slip target keeps the slip moving around it. Least
  squares with exponential forgetting (`memory_s`) fits the local line mu = mu0 + slope
  (lambda - lambda0) to measured mu against measured slip. Both pass through the same two
  first-order filters (`filter_time_s`), so the filters' lag does not bias the slope.
- **The target.** d(target)/dt = gain (slope - target_slope) lambda*^2 / mu*, at most
  `max_rate_per_s`, within [min_slip, max_slip]. The factor lambda*^2 / mu* is the inverse
  curvature of eq. (7) at its peak: a Newton-like step, so the search converges alike on
  asphalt (lambda* 0.17) and on ice (0.015). A small positive `target_slope` keeps the target
  just on the stable side of the peak, as antiskid practice does, and gives a curve without a
  peak (Burckhardt's ice: mu rises towards c1 and stays) an optimum.
- **It waits for the regulation** (Zhang & Ordonez): the target moves only once the slip has
  been steady for `settle_s`. Until then the friction measured where the slip is, is the
  estimate of mu* (low when off the peak: less torque, the safe side).
- **A new surface** shows as a measured mu `change_share` off the fitted line. The fit starts
  again from there. On a drop, the target is scaled down with mu (Burckhardt's optimal slips
  fall with their peaks), onto the rising side of the new curve, where the search climbs fast.
- Below `min_speed_mps` the estimate is held.

The estimator only moves the target. How fast the slip reference may follow it is ABLF's
`reference_rate_per_s` (controller_node/ablf.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from plant_node import dynamics

from .params import ControllerModel, EstimatorParams

MIN_MU = 0.01      # mu* is kept above this: it divides the search's step
DITHER_FULL_FROM_SLIP = 0.1     # below this target the dither shrinks with it: on ice the wheel could not follow


@dataclass
class FrictionSample:
    """What the estimator makes of one control sample (also for tests and plots)."""
    mu: float           # friction measured from the deceleration, filtered
    slip: float         # slip through the same filters
    slope: float        # fitted d(mu)/d(lambda)


class OptimalSlipEstimator:
    def __init__(self, params: EstimatorParams, model: ControllerModel, period_s: float,
                 initial_slip: float, initial_mu: float):
        self.p, self.model, self.period_s = params, model, period_s
        self.lambda_star = min(max(initial_slip, params.min_slip), params.max_slip)
        self.mu_star = initial_mu
        self._alpha = period_s / (params.filter_time_s + period_s)     # backward-Euler first order
        self._beta = period_s / (params.memory_s + period_s)
        self._v: list[float] | None = None          # [V through one filter, through two]
        self._slip = [0.0, 0.0]
        self._mean_slip = self._mean_mu = 0.0
        self._var_slip = self._cov = 0.0
        self._samples = 0
        self._slope = 0.0
        self._settled = 0               # samples the slip has stayed within settle_band of its recent mean
        self._changing = False          # a new surface: the fit starts again
        self._before = (0.0, 0.0)       # (target, mu) before the new surface
        self._phase = 0.0
        self.last = FrictionSample(initial_mu, 0.0, 0.0)

    @property
    def dither(self) -> float:
        """The dither to add to the slip target at this sample."""
        share = min(1.0, self.lambda_star / DITHER_FULL_FROM_SLIP)
        return self.p.dither_amplitude * share * math.sin(self._phase)

    def update(self, speed_mps: float, slip: float) -> FrictionSample:
        """One control sample: filter V and slip, measure mu, fit the slope, move the target."""
        p, a = self.p, self._alpha
        self._phase = (self._phase + 2.0 * math.pi * p.dither_hz * self.period_s) % (2.0 * math.pi)
        if self._v is None:
            self._v = [speed_mps, speed_mps]
            self._slip = [slip, slip]
            return self.last
        v1_old = self._v[1]
        self._v[0] += a * (speed_mps - self._v[0])
        self._v[1] += a * (self._v[0] - self._v[1])
        self._slip[0] += a * (slip - self._slip[0])
        self._slip[1] += a * (self._slip[0] - self._slip[1])
        accel = (self._v[1] - v1_old) / self.period_s      # dV/dt through the same two filters
        forces = dynamics.aero_forces(self.model.aero, self._v[1])
        mu = dynamics.friction_from_accel(self.model.aircraft, forces, accel)
        lam = self._slip[1]
        self._samples += 1
        b = self._beta if self._samples * self.period_s > p.filter_time_s * 4 else 1.0   # start on real data
        self._mean_slip += b * (lam - self._mean_slip)
        self._mean_mu += b * (mu - self._mean_mu)
        predicted = self._mean_mu + self._slope * (lam - self._mean_slip)
        searching = speed_mps > p.min_speed_mps
        if searching and self._samples * self.period_s > p.memory_s and \
                abs(mu - predicted) > p.change_share * predicted:
            # a new surface, not the curve's slope: the fit starts again from here
            if not self._changing:
                self._before, self._changing = (self.lambda_star, predicted), True
            self._mean_slip, self._mean_mu, self._var_slip, self._cov = lam, mu, 0.0, 0.0
            self._settled = 0
        d_slip = lam - self._mean_slip
        self._var_slip += b * (d_slip * d_slip - self._var_slip)
        self._cov += b * (d_slip * (mu - self._mean_mu) - self._cov)
        # The spread the dither leaves regularises the fit: without it the slope decays to 0.
        slope = self._slope = self._cov / (self._var_slip + p.slip_spread_floor ** 2)
        if self._changing and mu < self._before[1]:     # a drop: onto the new curve's rising side
            self.lambda_star = max(p.min_slip, self._before[0] * max(mu, 0.0) / self._before[1])
        # each step of the search waits for the regulation, so it never runs ahead of what was measured
        self._settled = self._settled + 1 if abs(lam - self._mean_slip) < p.settle_band else 0
        if searching and self._settled * self.period_s >= p.settle_s:
            self._changing = False
            rate = p.gain_per_s * (slope - p.target_slope) * self.lambda_star ** 2 / self.mu_star
            rate = min(max(rate, -p.max_rate_per_s), p.max_rate_per_s)
            self.lambda_star = min(max(self.lambda_star + rate * self.period_s, p.min_slip), p.max_slip)
            self.mu_star = max(self._mean_mu + slope * (self.lambda_star - self._mean_slip), MIN_MU)
        elif searching:
            self.mu_star = max(mu, MIN_MU)
        self.last = FrictionSample(mu, lam, slope)
        return self.last
