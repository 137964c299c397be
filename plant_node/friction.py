"""Tyre-runway friction curves mu(lambda), behind one small interface.

A curve is any object with `mu(slip) -> float` (slip clamped to [0, 1] by the caller) and
the two numbers the rest of the rig needs to name its operating regions: `mu_star` and
`lambda_star`. Add a runway or tyre model by adding a class here and a name to
`TireParams.model`.
"""

from __future__ import annotations

import bisect
import math
from typing import TYPE_CHECKING, Protocol, Sequence

if TYPE_CHECKING:       # numpy only where called: not in the node processes' start-up
    import numpy as np

from .params import RunwayParams, TireParams
from .pchip import Pchip, pchip_peak
from .surfaces import BURCKHARDT, PLATEAU_SHARE, burckhardt_mu, burckhardt_peak


class FrictionCurve(Protocol):
    mu_star: float
    lambda_star: float

    def mu(self, slip: float) -> float: ...


class PaperFriction:
    """Eq. (7): mu(lambda) = 2 mu* lambda* lambda / (lambda*^2 + lambda^2); peak mu* at lambda*."""

    def __init__(self, mu_star: float, lambda_star: float):
        self.mu_star = mu_star
        self.lambda_star = lambda_star
        self._two_mu_ls = 2.0 * mu_star * lambda_star
        self._ls2 = lambda_star * lambda_star

    def mu(self, slip: float) -> float:
        return self._two_mu_ls * slip / (self._ls2 + slip * slip)


class BurckhardtFriction:
    """Burckhardt: mu(lambda) = scale (c1 (1 - exp(-c2 lambda)) - c3 lambda); its peak computed
    (plant_node/surfaces.py)."""

    def __init__(self, c1: float, c2: float, c3: float, scale: float = 1.0):
        self.c1, self.c2, self.c3 = scale * c1, c2, scale * c3
        self.lambda_star, mu = burckhardt_peak(c1, c2, c3)
        self.mu_star = scale * mu

    def mu(self, slip: float) -> float:
        return burckhardt_mu(slip, self.c1, self.c2, self.c3)


class TableFriction(Pchip):
    """mu(lambda) through a table's points (tire.model: table), interpolated by the shape-preserving
    cubic of plant_node/pchip.py and held at the end points' values outside the table; mu times
    `scale`. Its peak is the interpolant's (the plateau rule of Burckhardt's ice where it has none)."""

    def __init__(self, slip: Sequence[float], mu: Sequence[float], scale: float = 1.0):
        super().__init__(slip, [scale * m for m in mu])
        self.lambda_star, self.mu_star = pchip_peak(self, PLATEAU_SHARE)

    mu = Pchip.__call__         # the interpolant itself: one call, no numpy


class Runway:
    """The friction curve at each distance from touchdown: `tire`, then each segment's from its
    `from_m` on (runway.segments), on one half of the runway (`side` left or right: the segments of
    that side and of both), or as one channel sees it (`side` None): where the halves differ, the
    half with the lower peak friction, under the slowest wheel that the plant reports. `mu_scale`
    scales every curve (a worn tyre)."""

    def __init__(self, tire: TireParams, runway: RunwayParams | None = None, side: str | None = None,
                 mu_scale: float = 1.0):
        segments = runway.segments if runway is not None else ()
        if side is None and not any(seg.side != "both" for seg in segments):
            side = "left"       # both halves alike: either
        if side is None:
            left, right = _profile(tire, segments, "left", mu_scale), _profile(tire, segments, "right", mu_scale)
            starts = sorted(set(left[0]) | set(right[0]))
            self.starts_m: list[float] = []
            self.curves: list[FrictionCurve] = []
            for at in starts:
                a, b = (p[1][bisect.bisect_right(p[0], at) - 1] for p in (left, right))
                curve = b if b.mu_star < a.mu_star else a
                if not self.curves or curve is not self.curves[-1]:
                    self.starts_m.append(at)
                    self.curves.append(curve)
        else:
            self.starts_m, self.curves = _profile(tire, segments, side, mu_scale)

    def index_at(self, distance_m: float) -> int:
        return max(bisect.bisect_right(self.starts_m, distance_m) - 1, 0)

    def next_start_m(self, index: int) -> float:
        """Where the surface after segment `index` begins (inf after the last)."""
        return self.starts_m[index + 1] if index + 1 < len(self.starts_m) else math.inf

    def optimal_slip_at(self, distance_m: np.ndarray) -> np.ndarray:
        """lambda* of the surface under the wheel at each distance."""
        import numpy as np
        idx = np.searchsorted(np.asarray(self.starts_m), np.asarray(distance_m, dtype=float), side="right") - 1
        return np.asarray([c.lambda_star for c in self.curves])[np.clip(idx, 0, None)]


def _profile(tire: TireParams, segments, side: str, mu_scale: float) -> tuple[list[float], list[FrictionCurve]]:
    """(starts, curves) along one half: `tire` from touchdown, then the segments of that half and of
    both; a segment of one half at 0 m replaces `tire` there."""
    starts: list[float] = [0.0]
    curves = [make_friction(tire, mu_scale)]
    for seg in segments:
        if seg.side not in ("both", side):
            continue
        if seg.from_m == starts[-1]:
            curves[-1] = make_friction(seg.tire, mu_scale)
        else:
            starts.append(seg.from_m)
            curves.append(make_friction(seg.tire, mu_scale))
    return starts, curves


def make_friction(tire: TireParams, mu_scale: float = 1.0) -> FrictionCurve:
    """The curve of `tire`, its mu times `mu_scale` as well (a wheel's worn tyre; 1: exactly `tire`'s)."""
    scale = tire.mu_scale if mu_scale == 1.0 else tire.mu_scale * mu_scale
    if tire.model == "paper":
        return PaperFriction(scale * tire.mu_star, tire.lambda_star)
    if tire.model == "burckhardt":
        return BurckhardtFriction(*BURCKHARDT[tire.surface], scale=scale)
    if tire.model == "table":
        return TableFriction(tire.table.slip, tire.table.mu, scale=scale)
    raise ValueError(f"tire.model: unknown friction curve {tire.model!r}")
