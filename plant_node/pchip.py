"""The shape-preserving piecewise cubic of Fritsch and Carlson (PCHIP) through a table's points.

Between two points the curve is the cubic Hermite polynomial with the points' values and slopes;
the slopes are chosen so that the curve never overshoots (F. N. Fritsch and R. E. Carlson,
"Monotone piecewise cubic interpolation", SIAM J. Numer. Anal. 17, 1980), in the form of
Fritsch and Butland (1984) that Moler's `pchip` and SciPy's `PchipInterpolator` use:

- at an inner point where the secants on either side differ in sign (or one is flat) the slope is
  0, so a local extremum of the data is one of the curve;
- elsewhere it is the weighted harmonic mean of the two secants, at most 3 times the smaller one,
  inside Fritsch and Carlson's region of monotonicity: each piece is monotone between its points;
- at either end, the three-point formula, set to 0 where its sign is not the secant's and limited
  to 3 secants where the data turn.

Each piece is monotone, so the curve lies between its two points and its extrema are points of
the table. numpy for building; the evaluation the plant calls 50 times a cycle is plain Python.
"""

from __future__ import annotations

from bisect import bisect_right
from typing import TYPE_CHECKING, Sequence, Union

if TYPE_CHECKING:
    import numpy as np

# numpy only where these are called: the node processes import this module and never need it
# (1.3 s of every node's start-up in the UML guest)
Points = Union[Sequence[float], "np.ndarray"]


def pchip_slopes(x: Points, y: Points) -> np.ndarray:
    """d(y)/d(x) of the interpolant at each point (x rising strictly, at least two points)."""
    import numpy as np
    xa, ya = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    h = np.diff(xa)
    delta = np.diff(ya) / h
    d = np.zeros_like(xa)
    if len(xa) == 2:
        d[:] = delta[0]         # one piece: the straight line
        return d
    w1 = 2.0 * h[1:] + h[:-1]
    w2 = h[1:] + 2.0 * h[:-1]
    same_sign = delta[:-1] * delta[1:] > 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        harmonic = (w1 + w2) / (w1 / delta[:-1] + w2 / delta[1:])
    d[1:-1] = np.where(same_sign, harmonic, 0.0)
    d[0] = _end_slope(h[0], h[1], delta[0], delta[1])
    d[-1] = _end_slope(h[-1], h[-2], delta[-1], delta[-2])
    return d


def _end_slope(h0: float, h1: float, delta0: float, delta1: float) -> float:
    """The three-point slope at an end, where h0 and delta0 are the end piece's, shape-preserved."""
    import numpy as np
    d = ((2.0 * h0 + h1) * delta0 - h0 * delta1) / (h0 + h1)
    if np.sign(d) != np.sign(delta0):
        return 0.0
    if np.sign(delta0) != np.sign(delta1) and abs(d) > abs(3.0 * delta0):
        return 3.0 * delta0
    return float(d)


class Pchip:
    """The interpolant as a polynomial in t = x - base on each piece, c0 + t (c1 + t (c2 + t c3)),
    held at the end points' values outside [x_0, x_n-1].

    `pieces[j]` = (base, c0, c1, c2, c3) of piece j = bisect_right(breaks, x), one of n + 1: 0 is
    the hold left of x_0, j in 1..n-1 the cubic on [x_j-1, x_j), n the hold from x_n-1 on. Plain
    floats, for a scalar evaluation without numpy's per-call cost (the plant's hot loop inlines
    it); the vectorised engine takes them as arrays."""

    def __init__(self, x: Points, y: Points):
        import numpy as np
        xa, ya = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        d = pchip_slopes(xa, ya)
        h = np.diff(xa)
        delta = np.diff(ya) / h
        c2 = (3.0 * delta - 2.0 * d[:-1] - d[1:]) / h
        c3 = (d[:-1] + d[1:] - 2.0 * delta) / (h * h)
        self.breaks: list[float] = xa.tolist()
        cubics = zip(xa[:-1].tolist(), ya[:-1].tolist(), d[:-1].tolist(), c2.tolist(), c3.tolist())
        self.pieces: list[tuple[float, float, float, float, float]] = [
            (self.breaks[0], float(ya[0]), 0.0, 0.0, 0.0), *cubics, (self.breaks[-1], float(ya[-1]), 0.0, 0.0, 0.0)]

    def __call__(self, x: float) -> float:
        base, c0, c1, c2, c3 = self.pieces[bisect_right(self.breaks, x)]
        t = x - base
        return c0 + t * (c1 + t * (c2 + t * c3))

    def values(self, x: np.ndarray) -> np.ndarray:
        """The interpolant at many points at once (figures, tests): the same arithmetic."""
        import numpy as np
        base, c0, c1, c2, c3 = np.asarray(self.pieces)[np.searchsorted(np.asarray(self.breaks), x, side="right")].T
        t = x - base
        return c0 + t * (c1 + t * (c2 + t * c3))


def pchip_peak(curve: Pchip, plateau_share: float) -> tuple[float, float]:
    """(x*, y*): where the interpolant peaks, and its value there.

    Each piece is monotone, so the maximum over the table is its largest point's value, reached
    first at that point. A curve that never falls after it (it rises to the table's end, or to a
    flat top) has no inner peak: x* is then the least x where it reaches `plateau_share` of its
    maximum, found on the cubic by bisection. y* is the interpolant at x*, so curve(x*) == y*."""
    ys = [piece[1] for piece in curve.pieces[1:]]       # the points' values, in order
    top = max(ys)
    first = ys.index(top)
    if min(ys[first:]) < top:       # it falls after its maximum: an inner peak, at a point
        x = curve.breaks[first]
        return x, curve(x)
    target = plateau_share * top
    k = next(i for i, y in enumerate(ys) if y >= target)
    if k == 0:
        x = curve.breaks[0]
        return x, curve(x)
    lo, hi = curve.breaks[k - 1], curve.breaks[k]     # piece k rises from below the target to it
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if curve(mid) < target:
            lo = mid
        else:
            hi = mid
    return hi, curve(hi)
