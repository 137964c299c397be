"""The vectorised landing engine: N resolved scenarios stepped together, one numpy array per state.

The same frame cycle as the in-process landing (abs_hil/rig/sim.py): at each frame instant the
plant reports V and w, the controller (every controller.period_s, held between) turns them into a
torque reference, the actuator reports its torque, and the plant integrates the frame at dt_s with
that torque held. The integrator is plant_node/plant.py's Euler step on its `EulerConstants`, the
same arithmetic in the same order on arrays, so that a landing's numbers are the scalar landing's
to the last bit; the controller calls `plant_node.dynamics` itself on arrays (its functions are
plain arithmetic); slip, friction and the barrier have array forms. tests/test_engine.py holds
the array forms to the scalar functions and the batch to the scalar landing.

Each landing stops on its own: a landing whose speed ends a frame below the stop speed lands that
frame again on its scalar plant, which stops it at the very step; it then leaves the batch, and
the arrays shrink. Once fewer than SCALAR_BELOW landings are left (WHEELS_SCALAR_BELOW on the aircraft
on its gear), the scalar plants integrate them all (numpy's fixed cost per call is then the larger).
`abs-hil bench --only engine` measures the throughput against the scalar landing.

The symmetric aircraft (identical mirror-placed wheels on a runway alike under both gears, no
crosswind, on the centreline) is one wheel standing for all, as plant.py integrates it; runway
segments across both halves change its curve at their distance. Any other aircraft is integrated
wheel by wheel with its lateral and yaw motion (`_wheels_frame`: plant.py's `_advance_wheels` on
arrays, rows landings and columns wheels): per-wheel tyres, sided runway segments (split friction),
crosswind, a lateral start, the pilot's nose-wheel steering and rudder. numpy's arctan2, sin, cos,
exp and sqrt stand for math's there: on this machine they are equal to the bit (tested). Each layout
of wheels on the gears lands as a group of its own.

In the engine today: ABLF (its known runway, the reference's ramp), PBM (and `off`), the ideal
actuator with its optional lag, the paper's, Burckhardt's and table friction curves (tables on the
symmetric aircraft only), the rig's supervision, one antiskid channel (controller.channels single:
the slowest wheel's speed, one torque on every brake), the pedal command. The summary adds max |y|,
max |psi|, the largest wheel offset and the runway excursion; brake heat is not summed. Anything
else (channels individual or paired, the BLDC, the estimated runway, autobrake, a rejected take-off,
the touchdown's air phase, bus faults) is refused in one line naming the key.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, Callable, Sequence

import numpy as np

from abs_hil.analysis import efficiency
from abs_hil.analysis.summary import SETTLE_S
from abs_hil.config.scenario import Scenario
from abs_hil.params import ScenarioError
from controller_node.sensors import unit_noise_array
from controller_node.supervisor import SECOND_DIFFERENCE_VARIANCE
from plant_node import dynamics
from plant_node.friction import BurckhardtFriction, PaperFriction, Runway, TableFriction, make_friction
from plant_node.gear import wheel_places
from plant_node.plant import EulerConstants, Plant, _curve_constants, asymmetry, euler_constants, make_plant
from plant_node.states import Region, regions_of

# Keys the engine takes per landing; every other key must be the same across the batch.
SAME_ACROSS = ("plant.dt_s", "plant.frame_period_s", "controller.period_s")
# Below this many landings left, the scalar plant's loop is cheaper than numpy's fixed cost per call
# (30 calls a step at about 0.5 us each, against about 0.65 us a step for one scalar landing; on the
# aircraft on its gear see WHEELS_SCALAR_BELOW).
SCALAR_BELOW = 24
# The aircraft on its gear: about 100 calls a step (about 50 us) against about 8 us a step for one scalar
# landing (measured on the split-crosswind campaign's variants).
WHEELS_SCALAR_BELOW = 8
LAW_ORDER = {"ablf": 0, "pbm": 1}
CHECK_FRAMES = 500      # how often land_batch asks whether to stop early (0.5 s of a landing)
# the ufunc behind np.clip (np.core before numpy 2), without its Python wrapper: a maximum and a minimum
# in one call
_clip: Any = getattr(np, "_core", None) or getattr(np, "core")
_clip = _clip.umath.clip


def supported(scn: Scenario) -> None:
    """Refuse, in one line naming the key, what the engine does not model."""
    if scn.controller.type not in ("ablf", "pbm", "off"):
        raise ScenarioError(f"controller.type: {scn.controller.type} is not in the vectorised engine "
                            "(ablf, pbm, off)")
    if scn.actuator.model != "ideal":
        raise ScenarioError(f"actuator.model: {scn.actuator.model} is not in the vectorised engine (ideal)")
    for key, tire in (("tire", scn.tire), ("controller.model.tire", scn.controller.model.tire)):
        if tire.model not in ("paper", "burckhardt", "table"):
            raise ScenarioError(f"{key}.model: {tire.model} is not in the vectorised engine")
    if scn.controller.knowledge == "estimated":
        raise ScenarioError("controller.knowledge: estimated is not in the vectorised engine (known, fixed)")
    if scn.faults:
        raise ScenarioError("faults: bus faults have no meaning in the engine")
    if scn.plant.rto.reject_speed_mps is not None:
        raise ScenarioError("plant.rto.reject_speed_mps: a rejected take-off (the thrust schedule) is not in the "
                            "vectorised engine")
    if scn.plant.touchdown.air_time_s > 0.0:     # without it WOW holds: touchdown protection never arms
        raise ScenarioError("plant.touchdown.air_time_s: the touchdown's air phase (weight on wheels, touchdown "
                            "protection) is not in the vectorised engine")
    if scn.controller.brake_command != "pedal":
        raise ScenarioError(f"controller.brake_command: {scn.controller.brake_command} is not in the vectorised "
                            "engine (pedal)")
    if scn.controller.reference_speed != "measured":
        raise ScenarioError(f"controller.reference_speed: {scn.controller.reference_speed} is not in the vectorised "
                            "engine (measured)")
    if scn.controller.channels != "single":
        raise ScenarioError(f"controller.channels: {scn.controller.channels} is not in the vectorised engine (single)")
    places = wheel_places(scn.aircraft, scn.wheel)
    if asymmetry(places, scn.plant, scn.runway, scn.wind, scn.initial) is not None:
        # the aircraft on its gear (plant.py's `_advance_wheels`), whose arrays inline eq. (7) and Burckhardt
        tires = [("tire", scn.tire)] + [(f"runway.segments[{i}].tire", seg.tire)
                                        for i, seg in enumerate(scn.runway.segments)]
        tires += [(f"aircraft.wheels[{p.number - 1}].tire", p.tire) for p in places if p.tire is not None]
        for key, tire in tires:
            if tire.model == "table":
                raise ScenarioError(f"{key}.model: table: a table curve on an aircraft other than symmetric (each "
                                    "wheel its own) is not in the vectorised engine (paper, burckhardt)")


def _stack(sections: Sequence[Any]) -> Any:
    """One section dataclass whose every numeric field is the array of the batch's values."""
    first = sections[0]
    values = {}
    for f in dataclasses.fields(first):
        column = [getattr(s, f.name) for s in sections]
        if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in column):
            values[f.name] = np.asarray(column, dtype=float)
        else:
            values[f.name] = column[0]
    return dataclasses.replace(first, **values)


def slip_of(speed_mps: np.ndarray, wheel_ground_mps: np.ndarray) -> np.ndarray:
    """Eq. (6) on arrays: (V - R w)/V clamped to [0, 1], 0 at standstill (dynamics.slip_ratio)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        s = (speed_mps - wheel_ground_mps) / speed_mps
    return np.where(speed_mps > 0.0, _clip(s, 0.0, 1.0), 0.0)


@dataclass
class Friction:
    """mu(lambda) of each landing's curve: eq. (7), Burckhardt or a table, chosen per landing.

    A table row holds its curve's breaks (padded with +inf to the batch's longest table) and its
    pieces (base, c0, c1, c2, c3) as plant_node/pchip.py's Pchip does (padded with zeros)."""
    paper: np.ndarray          # bool
    burckhardt: np.ndarray     # bool
    table: np.ndarray          # bool
    two_mu_ls: np.ndarray
    ls2: np.ndarray
    c1: np.ndarray
    c2: np.ndarray
    c3: np.ndarray
    breaks: np.ndarray         # (landings, points)
    pieces: np.ndarray         # (landings, points + 1, 5)
    lambda_star: np.ndarray
    mu_star: np.ndarray

    @classmethod
    def of(cls, tires) -> "Friction":
        return cls.of_curves([make_friction(t) for t in tires])

    @classmethod
    def of_curves(cls, curves: Sequence[Any]) -> "Friction":
        pick = lambda f, kind: np.asarray([f(c) if isinstance(c, kind) else 0.0 for c in curves])  # noqa: E731
        tables = [c if isinstance(c, TableFriction) else None for c in curves]
        points = max((len(t.breaks) for t in tables if t is not None), default=0)
        breaks = np.full((len(curves), points), np.inf)
        pieces = np.zeros((len(curves), points + 1, 5))
        for i, t in enumerate(tables):
            if t is not None:
                breaks[i, :len(t.breaks)] = t.breaks
                pieces[i, :len(t.pieces)] = t.pieces
        return cls(paper=np.asarray([isinstance(c, PaperFriction) for c in curves]),
                   burckhardt=np.asarray([isinstance(c, BurckhardtFriction) for c in curves]),
                   table=np.asarray([t is not None for t in tables]),
                   two_mu_ls=pick(lambda c: c._two_mu_ls, PaperFriction), ls2=pick(lambda c: c._ls2, PaperFriction),
                   c1=pick(lambda c: c.c1, BurckhardtFriction), c2=pick(lambda c: c.c2, BurckhardtFriction),
                   c3=pick(lambda c: c.c3, BurckhardtFriction), breaks=breaks, pieces=pieces,
                   lambda_star=np.asarray([c.lambda_star for c in curves]),
                   mu_star=np.asarray([c.mu_star for c in curves]))

    def mu(self, slip: np.ndarray) -> np.ndarray:
        with np.errstate(invalid="ignore", divide="ignore"):    # 0/0 on the other rows, not taken
            paper = self.two_mu_ls * slip / (self.ls2 + slip * slip)
        if self.paper.all():
            return paper
        burckhardt = self.c1 * (1.0 - np.exp(-self.c2 * slip)) - self.c3 * slip
        out = np.where(self.paper, paper, burckhardt)
        return np.where(self.table, self.table_mu(slip), out) if self.table.any() else out

    def table_mu(self, slip: np.ndarray) -> np.ndarray:
        """The table rows' mu (0 on the others): Pchip.__call__ on arrays, each row's piece the one
        bisect_right picks (the count of breaks at or below the slip), the same sum in the same order."""
        j = np.count_nonzero(slip[:, None] >= self.breaks, axis=1)
        base, c0, c1, c2, c3 = np.moveaxis(self.pieces[np.arange(len(slip)), j], -1, 0)
        t = slip - base
        return c0 + t * (c1 + t * (c2 + t * c3))


def barrier_gain(z: np.ndarray, k_a: np.ndarray, k_b: np.ndarray) -> np.ndarray:
    """Eq. (19) on arrays (controller_node.ablf.barrier_gain)."""
    return np.where(z > 0.0, k_b * k_b - z * z, k_a * k_a - z * z)


class Shared:
    """A value the whole batch indexes into, which compaction leaves whole (a flat table of curves)."""

    def __init__(self, value: Any):
        self.value = value


def _profiles(runways: Sequence[tuple[Sequence[float], Sequence[Any]]]) -> tuple[np.ndarray, np.ndarray, Shared]:
    """Each landing's runway (its segments' starts and curves) as arrays: (starts, base, curves), where
    landing i's segment k is row base[i] + k of the flat Friction `curves`, and starts[i] holds where
    each segment begins, padded with +inf (so that starts[i, k + 1] is the next start: inf after the last)."""
    most = max(len(st) for st, _ in runways)
    starts = np.full((len(runways), most + 1), np.inf)
    base = np.empty(len(runways), dtype=np.int64)
    flat: list[Any] = []
    for i, (st, curves) in enumerate(runways):
        starts[i, :len(st)] = st
        base[i] = len(flat)
        flat.extend(curves)
    return starts, base, Shared(Friction.of_curves(flat))


def segment_at(starts: np.ndarray, distance_m: np.ndarray) -> np.ndarray:
    """The segment under each distance (Runway.index_at, bisect_right less one, on arrays)."""
    return np.maximum(np.count_nonzero(distance_m[:, None] >= starts, axis=1) - 1, 0)


def _model_runway(scn: Scenario) -> tuple[list[float], list[Any]]:
    """ABLF's runway (controller_node/ablf.py): its model copy's segments where it knows the runway, as
    the single channel sees them; before the first crossing, its model tyre's curve."""
    c = scn.controller
    runway = Runway(c.model.tire, c.model.runway if c.knowledge == "known" else None)
    return runway.starts_m, [make_friction(c.model.tire)] + runway.curves[1:]


@dataclass
class BatchResult:
    """Per landing: what summary.json gives for an in-process landing."""
    ended: np.ndarray           # landed to its end (False only in a batch stopped early)
    stopped: np.ndarray
    stop_time_s: np.ndarray
    stop_distance_m: np.ndarray
    max_slip_after_1s: np.ndarray
    max_slip_error_after_1s: np.ndarray
    slip_rmse_after_1s: np.ndarray
    time_in_region_s: dict[str, np.ndarray]
    peak_torque_nm: np.ndarray
    lambda_star: np.ndarray
    k_c: np.ndarray
    antiskid_efficiency_torque: np.ndarray   # NaN: no braked phase
    antiskid_efficiency_slip: np.ndarray
    max_abs_y_m: np.ndarray
    max_abs_psi_deg: np.ndarray
    max_wheel_offset_m: np.ndarray
    runway_excursion: np.ndarray

    def summary(self, i: int) -> dict:
        return {"stopped": bool(self.stopped[i]), "stop_time_s": float(self.stop_time_s[i]),
                "stop_distance_m": float(self.stop_distance_m[i]),
                "max_slip_after_1s": float(self.max_slip_after_1s[i]),
                "max_slip_error_after_1s": float(self.max_slip_error_after_1s[i]),
                "slip_rmse_after_1s": float(self.slip_rmse_after_1s[i]),
                "time_in_region_s": {k: float(v[i]) for k, v in self.time_in_region_s.items()},
                "peak_torque_nm": float(self.peak_torque_nm[i]), "lambda_star": float(self.lambda_star[i]),
                "k_c": float(self.k_c[i]),
                "max_abs_y_m": float(self.max_abs_y_m[i]), "max_abs_psi_deg": float(self.max_abs_psi_deg[i]),
                "max_wheel_offset_m": float(self.max_wheel_offset_m[i]),
                "runway_excursion": bool(self.runway_excursion[i]),
                **{k: None if np.isnan(a[i]) else float(a[i]) for k, a in (
                    ("antiskid_efficiency_torque", self.antiskid_efficiency_torque),
                    ("antiskid_efficiency_slip", self.antiskid_efficiency_slip))}}


def land_batch(scenarios: Sequence[Scenario], scalar_below: int | None = None,
               on_end: Callable[[np.ndarray, "BatchResult"], None] | None = None,
               should_stop: Callable[[], bool] | None = None) -> BatchResult:
    """Land every scenario; the result's arrays are in the order given. A batch (what is left of
    it) smaller than `scalar_below` (by default SCALAR_BELOW, or WHEELS_SCALAR_BELOW for the aircraft on
    its gear) is integrated by the landings' scalar plants. `on_end` gets the
    indices of the landings that have just ended, and the result so far; `should_stop`, asked every
    CHECK_FRAMES frames, ends the batch early (the result's `ended` says which landings are in it).

    The symmetric aircraft (one wheel standing for all, plant.py) and each layout of wheels on the
    gears of the others land as groups of their own, one after another."""
    if not scenarios:
        raise ScenarioError("campaign: no landings to run")
    for scn in scenarios:
        supported(scn)
    for key in SAME_ACROSS:
        section, name = key.split(".")
        values = {getattr(getattr(s, section), name) for s in scenarios}
        if len(values) > 1:
            raise ScenarioError(f"{key}: must be the same for every landing of a batch (got {sorted(values)})")
    n = len(scenarios)
    true_lam = np.asarray([s.tire.optimal_slip for s in scenarios])        # in the order given
    k_b = np.asarray([s.controller.ablf.k_b for s in scenarios])
    acc = Accumulator(n, true_lam, true_lam + k_b, k_b, np.asarray([s.runway.width_m for s in scenarios]))
    groups: dict[tuple, list[int]] = {}
    for i, scn in enumerate(scenarios):
        groups.setdefault(_group_of(scn), []).append(i)
    scalar = ScalarPlants(scenarios)
    for group, members in groups.items():
        if not _land_group(scenarios, members, group, acc, scalar, scalar_below, on_end, should_stop):
            break
    return acc.result()


def _group_of(scn: Scenario) -> tuple:
    """("symmetric",), or ("wheels", each wheel's gear in number order): the landings integrated alike."""
    places = wheel_places(scn.aircraft, scn.wheel)
    if asymmetry(places, scn.plant, scn.runway, scn.wind, scn.initial) is None:
        return ("symmetric",)
    return ("wheels", tuple(p.gear for p in places))


def _land_group(scenarios: Sequence[Scenario], members: Sequence[int], key: tuple, acc: "Accumulator",
                scalar: "ScalarPlants", scalar_below: int | None,
                on_end: Callable[[np.ndarray, "BatchResult"], None] | None,
                should_stop: Callable[[], bool] | None) -> bool:
    """Land the scenarios numbered `members`, into `acc`; False if asked to stop."""
    base = scenarios[members[0]]
    dt, frame = base.plant.dt_s, base.plant.frame_period_s
    steps = base.plant.steps_per_frame
    control_every = round(base.controller.period_s / frame)
    # ABLF's landings first, then PBM's, then the rest: each law computes on its own slice
    order = sorted(members, key=lambda i: LAW_ORDER.get(scenarios[i].controller.type, len(LAW_ORDER)))
    ordered = [scenarios[i] for i in order]
    n = len(order)
    col = lambda get: np.asarray([float(get(s)) for s in ordered])  # noqa: E731
    lag = col(lambda s: s.actuator.ideal_lag_s)
    # Everything a landing in the batch carries, as arrays (or sections of arrays): compacted together.
    b: dict[str, Any] = {
        "idx": np.asarray(order),       # where each landing's results go
        "ac": _stack([s.aircraft for s in ordered]), "ae": _stack([s.aero for s in ordered]),
        "wh": _stack([s.wheel for s in ordered]),
        "m_ac": _stack([s.controller.model.aircraft for s in ordered]),
        "m_ae": _stack([s.controller.model.aero for s in ordered]),
        "m_wh": _stack([s.controller.model.wheel for s in ordered]),
        # the runway under the channel's wheel (the plant's, for a symmetric aircraft) and ABLF's, per segment
        **dict(zip(("ch_starts", "ch_base", "ch_flat"), _profiles([(r.starts_m, r.curves) for r in (
            Runway(s.tire, s.runway) for s in ordered)]))),
        **dict(zip(("m_starts", "m_base", "m_flat"), _profiles([_model_runway(s) for s in ordered]))),
        "seg": np.zeros(n, dtype=np.int64),            # the plant's segment (symmetric aircraft)
        "abl_seg": np.zeros(n, dtype=np.int64), "abl_dist": np.zeros(n),   # ABLF's segment and distance
        "abl_step": col(lambda s: s.controller.ablf.reference_rate_per_s * s.controller.period_s),
        "period": col(lambda s: s.controller.period_s),
        "v_stop": col(lambda s: s.plant.stop_speed_mps), "t_max": col(lambda s: s.plant.max_time_s),
        "ablf_on": np.asarray([s.controller.type == "ablf" for s in ordered]),
        "k": col(lambda s: s.controller.ablf.k_per_s), "k_a": col(lambda s: s.controller.ablf.k_a),
        "k_b": col(lambda s: s.controller.ablf.k_b),
        "torque_max": col(lambda s: s.controller.torque_max_nm), "act_max": col(lambda s: s.actuator.torque_max_nm),
        "alpha": np.where(lag == 0.0, 1.0, -np.expm1(-frame / np.where(lag == 0.0, 1.0, lag))),
        "lam_star": np.asarray([s.controller.model.tire.optimal_slip for s in ordered]),   # the law's target
        # the sensors (controller_node/sensors.py): wheel-speed noise, and the latency as a ring of references
        "noise_sd": col(lambda s: s.controller.sensors.wheel_speed_noise_sd_radps),
        "noise_seed": np.asarray([s.controller.sensors.noise_seed for s in ordered], dtype=np.int64),
        "latency": np.asarray([s.controller.sensors.latency_periods for s in ordered], dtype=np.int64),
        **_pbm_params(ordered, base.controller.period_s),
        **{f"fs_{a}": col(lambda s, a=a: getattr(s.controller.failsafe, a)) for a in FAILSAFE_KEYS},
        **_handover_params(ordered),
        # state
        "v": col(lambda s: s.initial.aircraft_speed_mps),
        "w": col(lambda s: s.initial.wheel_ground_speed_mps / s.wheel.radius_m),
        "x": np.zeros(n), "t": np.zeros(n),      # one instant for the batch, kept per landing to compact alike
        "ref": np.zeros(n),             # the held torque reference
        "y": np.zeros(n),               # the actuator's torque
        "last_v": np.full(n, np.nan),   # the supervisor's previous sample
        "failsafe": np.zeros(n, dtype=bool), "good": np.zeros(n),
        "last_nm": np.zeros(n),         # the supervisor's last command, where a hand-over ramps from
        # its sensor monitor (controller_node/supervisor.py SensorMonitor)
        "mon_prev": np.full(n, np.nan), "mon_before": np.full(n, np.nan), "mon_repeats": np.zeros(n),
        "mon_mean_square": np.zeros(n), "mon_over": np.zeros(n), "mon_failed": np.zeros(n, dtype=bool),
        # PBM's state (controller_node/pbm.py): estimated reference, bias, lead filter
        "pbm_ref": np.full(n, np.nan), "pbm_bias": np.zeros(n), "pbm_x": np.zeros(n), "pbm_y": np.zeros(n),
        "ablf_released": np.zeros(n, dtype=bool),      # ABLF's release beyond the barrier (ablf.py)
        "abl_ref": np.asarray([s.controller.model.tire.optimal_slip for s in ordered]),   # its slip reference
        "mode_off": np.zeros(n, dtype=bool),           # the last command's mode is OFF
        "n_wheels": np.asarray([float(len(wheel_places(s.aircraft, s.wheel))) for s in ordered]),
        # the wheels' and the nose wheel's places (x, y from the CG), for the largest offset from the centreline
        **dict(zip(("pt_x", "pt_y"), _points(ordered))),
        "y_m": np.zeros(n), "psi": np.zeros(n),       # the body's offset and heading (the symmetric aircraft's 0)
    }
    b["sc"] = _euler_constants(b, dt)
    wheels = key[0] == "wheels"
    if wheels:
        b.update(_wheel_state(ordered, order, scalar, dt))
    depth = int(b["latency"].max()) + 1
    b["sent"] = np.zeros((n, depth))    # the references of the last `depth` samples
    noisy, late = bool((b["noise_sd"] > 0.0).any()), depth > 1
    acc.track(b["idx"], b["pt_x"], b["pt_y"], b["y_m"], b["psi"])     # the first row's lateral figures
    integrate = _integrate_wheels if wheels else _integrate
    if scalar_below is None:
        scalar_below = WHEELS_SCALAR_BELOW if wheels else SCALAR_BELOW

    frame_k = 0
    while b["idx"].size:
        if should_stop is not None and frame_k % CHECK_FRAMES == 0 and should_stop():
            return False
        v, w, t = b["v"], b["w"], b["t"]
        slip = slip_of(v, b["wh"].radius_m * w)          # the frame instant t_k: the plant's outputs
        ending = t >= b["t_max"]
        if ending.any():                                # not stopped by plant.max_time_s: the last row
            acc.row(b["idx"][ending], slip[ending], b["y"][ending], t[ending], _braking(b, ending, slip[ending]))
            acc.end(b["idx"][ending], t[ending], b["x"][ending], stopped=False)
            if on_end is not None:
                on_end(b["idx"][ending], acc.result())
            b = _compact(b, ~ending)
            if not b["idx"].size:
                break
            v, w, t = b["v"], b["w"], b["t"]
            slip = slip[~ending]
        if frame_k % control_every == 0:
            sample = frame_k // control_every
            u = _control(b, sample if noisy else None)
            if late:                    # sample k's reference acts at sample k + latency (0 before)
                b["sent"][:, sample % depth] = u
                u = b["sent"][np.arange(u.size), (sample - b["latency"]) % depth]
            b["ref"] = u
            b["last_v"] = v.copy()
        clipped = _clip(np.where(b["ref"] > 0.0, b["ref"], 0.0), 0.0, b["act_max"])
        b["y"] = b["y"] + b["alpha"] * (clipped - b["y"])
        acc.row(b["idx"], slip, b["y"], t, _braking(b, slice(None), slip))
        stopped, stop_t, stop_x = integrate(b, steps, dt, float(t[0]), scalar, scalar_below)
        frame_k += 1
        if wheels:                                      # every row's lateral figures, the stop's among them
            acc.track(b["idx"], b["pt_x"], b["pt_y"], b["y_m"], b["psi"])
        if stopped.any():                               # the stop instant closes each trace
            wh = b["wh"]
            stop_slip = slip_of(b["v"][stopped], wh.radius_m[stopped] * b["w"][stopped])
            acc.row(b["idx"][stopped], stop_slip, b["y"][stopped], stop_t[stopped],
                    _braking(b, stopped, stop_slip))
            acc.end(b["idx"][stopped], stop_t[stopped], stop_x[stopped], stopped=True)
            if on_end is not None:
                on_end(b["idx"][stopped], acc.result())
            b = _compact(b, ~stopped)
    return True


FAILSAFE_KEYS = ("failsafe_torque_nm", "recover_samples", "wheel_overspeed_mps", "max_speed_step_mps",
                 "locked_wheel_slip", "locked_wheel_min_speed_mps")


def _handover_params(scenarios: Sequence[Scenario]) -> dict[str, np.ndarray]:
    """The dropout, the pilot's command, the hand-over ramp and the sensor monitor's limits per
    landing, computed as the scalar Supervisor and SensorMonitor compute them."""
    c = [s.controller for s in scenarios]
    col = lambda values: np.asarray([float(v) for v in values])  # noqa: E731
    return {"hydroplane_on": np.asarray([p.protections.hydroplane_enabled for p in c]),
            "hydroplane_delta": col(p.protections.hydroplane_speed_delta_mps for p in c),
            "dropout": col(p.dropout_speed_mps for p in c), "pedal": col(p.pedal_torque_nm for p in c),
            "failed_nm": col(min(p.pedal_torque_nm, p.sensor_check.failed_torque_nm) for p in c),
            "ramp_step": col(p.pedal_ramp_nm_per_s * p.period_s for p in c),
            "mon_min_speed": col(p.sensor_check.min_speed_mps for p in c),
            "mon_stuck": col(p.sensor_check.stuck_samples for p in c),
            "mon_alpha": col(min(1.0, p.period_s / p.sensor_check.noise_window_s) for p in c),
            "mon_limit": col(SECOND_DIFFERENCE_VARIANCE * p.sensor_check.noise_sd_limit_radps ** 2 for p in c),
            "mon_implausible": col(p.sensor_check.implausible_samples for p in c)}


def _ramp_toward(last: np.ndarray, target: np.ndarray, step: np.ndarray) -> np.ndarray:
    """supervisor.ramp_toward on arrays."""
    d = target - last
    return last + np.where(d > step, step, np.maximum(d, -step))


def _monitor(b: dict[str, Any], v: np.ndarray, w: np.ndarray, overspeed: np.ndarray) -> np.ndarray:
    """One sample of every landing's SensorMonitor (controller_node/supervisor.py); the new
    failed flags (latched). A failed landing's monitor state moves on unread, as nothing reads it."""
    checked = v > b["mon_min_speed"]
    prev, before = b["mon_prev"], b["mon_before"]
    repeats = np.where(checked & (w == prev), b["mon_repeats"] + 1.0, 0.0)
    with np.errstate(invalid="ignore"):
        d2 = w - 2.0 * prev + before
        ms = b["mon_mean_square"]
        ms = np.where(np.isnan(before), ms, ms + b["mon_alpha"] * (d2 * d2 - ms))
    over = np.where(overspeed, b["mon_over"] + 1.0, 0.0)
    failed = b["mon_failed"] | (checked & ((repeats >= b["mon_stuck"]) | (ms > b["mon_limit"])
                                           | (over >= b["mon_implausible"])))
    b["mon_before"], b["mon_prev"] = prev, w.copy()
    b["mon_repeats"], b["mon_mean_square"], b["mon_over"], b["mon_failed"] = repeats, ms, over, failed
    return failed


@dataclass
class Braking:
    """What the efficiency of a stop needs of one trace row (abs_hil/analysis/efficiency.py), per landing."""
    off: np.ndarray             # the command's mode is OFF
    mu_ratio: np.ndarray        # mu(lambda) / mu_max
    transmitted_nm: np.ndarray  # the brake's torque, no more than the tyre's on a locked wheel
    static_nm: np.ndarray       # the available torque but the spin-down: mu_max N R - B w*
    peak_wheel_radps: np.ndarray  # w* = (1 - lambda*) V / R
    inertia_kgm2: np.ndarray
    lambda_star: np.ndarray     # of the known curve under the channel's wheel


def _braking(b: dict[str, Any], rows: Any, slip: np.ndarray) -> Braking:
    """The efficiency's figures of the trace row of landings `rows` (abs_hil/analysis/efficiency.py's
    arithmetic on the known curve under the channel's wheel, as efficiency.channel_friction takes it by
    the distance, and eq. (1)'s load shared by the wheels)."""
    whole = isinstance(rows, slice)       # every landing: the sections as they are, not copied
    ac, ae, wh = (b[k] if whole else _take(b[k], rows) for k in ("ac", "ae", "wh"))
    v = b["v"][rows]
    # the curve of the surface at the CG's distance, as the single channel sees it (efficiency.channel_friction)
    at = b["ch_base"][rows] + segment_at(b["ch_starts"][rows], b["x"][rows])
    fr = _take_kept(b, "ch_flat", b["ch_flat"].value, at) if whole else _take(b["ch_flat"].value, at)
    mu = fr.mu(slip)
    load = dynamics.main_gear_load_n(ac, dynamics.aero_forces(ae, v), mu) / b["n_wheels"][rows]
    r = wh.radius_m
    w_star = efficiency.peak_wheel_speed_radps(v, fr.lambda_star, r)
    y = b["y"][rows]
    return Braking(off=b["mode_off"][rows], mu_ratio=mu / fr.mu_star,
                   transmitted_nm=efficiency.transmitted_torque_nm(y, slip, efficiency.peak_friction_torque_nm(
                       mu, load, r)),
                   static_nm=efficiency.peak_friction_torque_nm(fr.mu_star, load, r) - wh.viscous_drag_nms_per_rad
                   * w_star, peak_wheel_radps=w_star, inertia_kgm2=wh.inertia_kgm2, lambda_star=fr.lambda_star)


class Accumulator:
    """summary.json's figures, accumulated row by row (abs_hil/analysis/summary.py's arithmetic)."""

    def __init__(self, n: int, true_lam: np.ndarray, k_c: np.ndarray, k_b: np.ndarray, width_m: np.ndarray):
        self.true_lam, self.k_c, self.k_b, self.width_m = true_lam, k_c, k_b, width_m
        z = lambda: np.zeros(n)  # noqa: E731
        self.max_abs_y, self.max_abs_psi, self.widest = z(), z(), z()
        self.stop_time_s, self.stop_distance_m, self.peak_torque_nm = z(), z(), z()
        self.max_slip, self.max_err, self.err2, self.count = z(), z(), z(), z()
        self.regions = {"healthy": z(), "light": z(), "deep": z()}
        self.stopped = np.zeros(n, dtype=bool)
        self.ended = np.zeros(n, dtype=bool)
        self.prev_t = np.full(n, np.nan)
        self.prev_region = np.zeros(n)
        # the efficiency's sums over the braked phase (from the first torque to the first OFF after it)
        self.applied, self.phase_over, self.prev_braked = (np.zeros(n, dtype=bool) for _ in range(3))
        self.slip_num, self.braked_s, self.torque_num, self.torque_den = z(), z(), z(), z()
        self.prev_mu_ratio, self.prev_transmitted, self.prev_static, self.prev_w_star = z(), z(), z(), z()

    def row(self, at: np.ndarray, slip: np.ndarray, torque: np.ndarray, time_s: np.ndarray,
            braking: Braking) -> None:
        """One trace row of landings `at`; the region of each one's previous row holds until now."""
        held = np.where(np.isnan(self.prev_t[at]), 0.0, time_s - self.prev_t[at])
        self._efficiency(at, held, torque, braking)
        for name, r in (("healthy", Region.HEALTHY), ("light", Region.LIGHT), ("deep", Region.DEEP)):
            self.regions[name][at] += np.where(self.prev_region[at] == r, held, 0.0)
        self.prev_t[at] = time_s
        lam = braking.lambda_star      # of the surface under the channel's wheel (summary.lambda_star_along)
        self.prev_region[at] = regions_of(slip, lam, lam + self.k_b[at])
        after = time_s >= SETTLE_S
        err = slip - lam
        self.max_slip[at] = np.where(after, np.maximum(self.max_slip[at], slip), self.max_slip[at])
        self.max_err[at] = np.where(after, np.maximum(self.max_err[at], np.abs(err)), self.max_err[at])
        self.err2[at] += np.where(after, err * err, 0.0)
        self.count[at] += after
        self.peak_torque_nm[at] = np.maximum(self.peak_torque_nm[at], torque)

    def track(self, at: np.ndarray, pt_x: np.ndarray, pt_y: np.ndarray, y_m: np.ndarray, psi: np.ndarray) -> None:
        """One trace row's lateral figures (summary.gear_figures): |y|, |psi| and the largest offset of a
        wheel from the centreline, point_on_runway_m's lateral part with numpy's sin and cos as there."""
        self.max_abs_y[at] = np.maximum(self.max_abs_y[at], np.abs(y_m))
        self.max_abs_psi[at] = np.maximum(self.max_abs_psi[at], np.abs(psi))
        offset = np.abs(y_m[:, None] + pt_x * np.sin(psi)[:, None] + pt_y * np.cos(psi)[:, None]).max(axis=1)
        self.widest[at] = np.maximum(self.widest[at], offset)

    def _efficiency(self, at: np.ndarray, held: np.ndarray, torque: np.ndarray, now: Braking) -> None:
        """The previous row's share of the two methods' integrals (it holds until now; its w* rate the
        forward difference to now, as efficiency.py's), then this row's figures for the next."""
        was = self.prev_braked[at]
        self.slip_num[at] += np.where(was, held * self.prev_mu_ratio[at], 0.0)
        self.braked_s[at] += np.where(was, held, 0.0)
        self.torque_num[at] += np.where(was, held * self.prev_transmitted[at], 0.0)
        spin_down = now.inertia_kgm2 * (now.peak_wheel_radps - self.prev_w_star[at])
        self.torque_den[at] += np.where(was, held * self.prev_static[at] - spin_down, 0.0)
        applied = self.applied[at] | (torque > 0.0)
        over = self.phase_over[at] | (applied & now.off)
        self.applied[at], self.phase_over[at], self.prev_braked[at] = applied, over, applied & ~over
        self.prev_mu_ratio[at], self.prev_transmitted[at] = now.mu_ratio, now.transmitted_nm
        self.prev_static[at], self.prev_w_star[at] = now.static_nm, now.peak_wheel_radps

    def end(self, at: np.ndarray, time_s: np.ndarray, distance_m: np.ndarray, stopped: bool) -> None:
        self.stop_time_s[at], self.stop_distance_m[at], self.stopped[at] = time_s, distance_m, stopped
        self.ended[at] = True

    def result(self) -> BatchResult:
        rmse = np.where(self.count > 0, np.sqrt(self.err2 / np.maximum(self.count, 1)), 0.0)
        with np.errstate(invalid="ignore", divide="ignore"):     # no braked phase: NaN, None in the summary
            e_torque = np.where(self.torque_den > 0.0, self.torque_num / self.torque_den, np.nan)
            e_slip = np.where(self.braked_s > 0.0, self.slip_num / self.braked_s, np.nan)
        return BatchResult(self.ended, self.stopped, self.stop_time_s, self.stop_distance_m, self.max_slip,
                           self.max_err, rmse, self.regions, self.peak_torque_nm, self.true_lam, self.k_c,
                           e_torque, e_slip, self.max_abs_y, np.degrees(self.max_abs_psi), self.widest,
                           self.widest > 0.5 * self.width_m)


def _compact(b: dict[str, Any], keep: np.ndarray) -> dict[str, Any]:
    """The batch without the landings that have ended."""
    out: dict[str, Any] = {}
    for key, value in b.items():
        if isinstance(value, FrameCache):        # made again for the landings left
            continue
        if isinstance(value, Shared):
            out[key] = value
        else:
            out[key] = value[keep] if isinstance(value, np.ndarray) else _take(value, keep)
    return out


def _points(scenarios: Sequence[Scenario]) -> tuple[np.ndarray, np.ndarray]:
    """Each landing's braked wheels and nose wheel, (x, y) from the CG (summary.gear_figures' points),
    padded with the nose wheel where a landing has fewer wheels than the batch's most."""
    points = [[(p.x_m, p.y_m) for p in wheel_places(s.aircraft, s.wheel)] + [(s.aircraft.nose_gear_arm_m, 0.0)]
              for s in scenarios]
    most = max(len(p) for p in points)
    padded = np.asarray([p + [p[-1]] * (most - len(p)) for p in points])
    return padded[:, :, 0], padded[:, :, 1]


def _euler_constants(b: dict[str, Any], dt: float) -> EulerConstants:
    """plant.py's constants of every landing in the batch, one array per field."""
    k = euler_constants(b["ac"], b["ae"], b["wh"], dt)
    shape = b["v"].shape
    arrays = {f.name: np.broadcast_to(np.asarray(getattr(k, f.name), dtype=float), shape).copy()
              for f in dataclasses.fields(k)}
    return EulerConstants(**arrays)     # type: ignore[arg-type]  # arrays for its floats: the same arithmetic


def _integrate(b: dict[str, Any], steps: int, dt: float, t0_s: float, scalar: "ScalarPlants",
               scalar_below: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """t_k -> t_k+1 at dt with the actuator's torque held: plant_node/plant.py's Euler step.

    On arrays, with every temporary preallocated and no test inside the frame but the runway's next
    segment: a landing whose V ends the frame below its stop speed is landed again from the frame's
    start by its own scalar `Plant`, which stops it at the very step, as `abs-hil sim` does. (V falls
    monotonically near the stop speed: braking, drag and the tyre all act against it, and idle thrust
    is far below them at 0.1 m/s, so a landing cannot dip under the stop speed and climb back within
    one frame.) A batch smaller than `scalar_below` goes to the scalar plants altogether: there numpy's
    fixed cost per call exceeds the scalar loop's per landing. Returns (stopped, the stopped ones' time
    and distance); the batch's time moves to the end of the frame."""
    v, w, x, seg = b["v"], b["w"], b["x"], b["seg"]
    n = v.size
    stopped = np.zeros(n, dtype=bool)
    stop_t, stop_x = np.zeros(n), np.zeros(n)
    t_end = t0_s
    for _ in range(steps):
        t_end += dt         # the same float sum as the scalar plant's
    redo = np.arange(n) if n < scalar_below else None
    if redo is None:
        start = v.copy(), w.copy(), x.copy(), seg.copy()
        _euler_frame(b, v, w, x, steps, dt)
        redo = np.flatnonzero(v < b["v_stop"])
    else:
        start = v, w, x, seg
    for i in redo:
        plant = scalar.at(int(b["idx"][i]))
        s = plant.state
        s.time_s, s.aircraft_speed_mps, s.wheel_speed_radps, s.distance_m = (
            t0_s, float(start[0][i]), float(start[1][i]), float(start[2][i]))
        plant.segment = int(start[3][i])
        plant.friction = plant.runway.curves[plant.segment]
        stopped[i] = plant.advance(float(b["y"][i]), steps)
        v[i], w[i], x[i], seg[i] = s.aircraft_speed_mps, s.wheel_speed_radps, s.distance_m, plant.segment
        stop_t[i], stop_x[i] = s.time_s, s.distance_m
    b["t"] = np.full(n, t_end)
    return stopped, stop_t, stop_x


def _euler_frame(b: dict[str, Any], v: np.ndarray, w: np.ndarray, x: np.ndarray, steps: int, dt: float) -> None:
    """`steps` Euler steps of every landing in place, the torque held (the hot loop of a campaign):
    30 ufunc calls a step on the paper's curve, each into a preallocated array (out given by position,
    which numpy parses faster than the keyword; np.maximum takes it only as the keyword). A landing
    onto the runway's next segment (x at or beyond its start) takes its curve from the next step on,
    as the scalar plant does; the test is made only in a frame where some landing can reach one."""
    sc, torque_nm = b["sc"], b["y"]
    seg, starts, base, flat = b["seg"], b["ch_starts"], b["ch_base"], b["ch_flat"].value
    fr = _take(flat, base + seg)
    rows = np.arange(v.size)
    x_next = starts[rows, seg + 1]
    # within a frame x gains less than twice V times its length (V cannot double in a millisecond)
    reach = bool((x + 2.0 * steps * dt * v >= x_next).any())
    crossed = np.empty(v.shape, dtype=bool)
    mul, add, sub, div, mx = np.multiply, np.add, np.subtract, np.divide, np.maximum
    lam, a, c, mu, ml, mu_b = (np.empty_like(v) for _ in range(6))
    torque_term = torque_nm * sc.wheel_torque
    r, ab, hc = sc.radius_m, sc.ab, sc.hc
    l0, l1, l2, f0, f1, f2 = sc.load0, sc.load1, sc.load2, sc.force0, sc.force1, sc.force2
    keep, wmu, dtm = sc.wheel_keep, sc.wheel_mu, sc.dt_per_m
    neg_c2 = -fr.c2
    any_paper, any_burck, any_table = fr.paper.any(), fr.burckhardt.any(), fr.table.any()
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        for _ in range(steps):
            mul(r, w, lam)
            sub(v, lam, lam)
            div(lam, v, lam)
            mx(lam, 0.0, out=lam)     # eq. (6); lambda <= 1 already, as w >= 0 (plant.py's clamp never acts)
            if any_paper:                                       # eq. (7)
                mul(lam, lam, a)
                add(a, fr.ls2, a)
                mul(lam, fr.two_mu_ls, mu)
                div(mu, a, mu)
            if any_burck:                                       # Burckhardt
                mul(lam, neg_c2, a)
                np.exp(a, a)
                sub(1.0, a, a)
                mul(a, fr.c1, a)
                mul(lam, fr.c3, c)
                sub(a, c, mu_b)
                if any_paper or any_table:
                    np.copyto(mu, mu_b, where=fr.burckhardt)
                else:
                    mu, mu_b = mu_b, mu
            if any_table:                                       # a table
                np.copyto(mu, fr.table_mu(lam), where=fr.table)
            mul(v, l2, a)
            add(a, l1, a)
            mul(a, v, a)
            add(a, l0, a)
            mul(mu, hc, c)
            add(c, ab, c)
            div(a, c, a)                                    # n*N_1, eq. (1)
            mul(mu, a, ml)
            mul(v, f2, c)
            add(c, f1, c)
            mul(c, v, c)
            add(c, f0, c)
            sub(c, ml, c)
            mul(c, dtm, c)                                  # dt dV/dt, eq. (4)
            mul(v, dt, a)
            add(x, a, x)
            add(v, c, v)
            mul(w, keep, w)                                 # w + dt dw/dt, eq. (5)
            mul(ml, wmu, a)
            add(w, a, w)
            sub(w, torque_term, w)
            mx(w, 0.0, out=w)          # the wheel cannot spin backwards: a locked wheel stays locked
            if reach:
                np.greater_equal(x, x_next, crossed)
                if crossed.any():       # onto the next surface from the next step on
                    on = np.flatnonzero(crossed)
                    seg[on] += 1
                    x_next[on] = starts[on, seg[on] + 1]
                    now = _take(flat, base[on] + seg[on])
                    for f in dataclasses.fields(fr):
                        getattr(fr, f.name)[on] = getattr(now, f.name)
                    neg_c2 = -fr.c2
                    any_paper, any_burck, any_table = fr.paper.any(), fr.burckhardt.any(), fr.table.any()


class ScalarPlants:
    """The scalar plant of each landing (plant_node/plant.py), made when first needed: it lands a
    landing's last frame and a small batch's every frame."""

    def __init__(self, scenarios: Sequence[Scenario]):
        self.scenarios = scenarios
        self.plants: dict[int, Plant] = {}

    def at(self, i: int) -> Plant:
        if i not in self.plants:
            self.plants[i] = make_plant(self.scenarios[i])
        return self.plants[i]


def _take(section: Any, keep: np.ndarray | slice) -> Any:
    """A section of arrays (or the Friction, or the EulerConstants) with every array cut to `keep`."""
    values = {f.name: getattr(section, f.name)[keep] for f in dataclasses.fields(section)
              if isinstance(getattr(section, f.name), np.ndarray)}
    return dataclasses.replace(section, **values)


def _take_kept(b: dict[str, Any], name: str, section: Any, at: np.ndarray | slice) -> Any:
    """_take(section, at), kept in the batch while `at` stays the same (a landing's curve changes only
    where it crosses onto another surface; compaction drops what is kept): read only."""
    kept = b.get("kept")
    if kept is None:
        kept = b["kept"] = FrameCache({})
    prev = kept.value.get(name)
    if prev is not None and (prev[0] == at if isinstance(at, slice) else np.array_equal(prev[0], at)):
        return prev[1]
    value = _take(section, at)
    kept.value[name] = (at if isinstance(at, slice) else at.copy(), value)
    return value


def _pbm_params(scenarios: Sequence[Scenario], period_s: float) -> dict[str, np.ndarray]:
    """PBM's gains per landing, and its lead filter's Tustin coefficients (pbm.LeadFilter)."""
    col = lambda get: np.asarray([float(get(s.controller.pbm)) for s in scenarios])  # noqa: E731
    zero, pole = col(lambda p: p.lead_zero_s), col(lambda p: p.lead_pole_s)
    den = 2.0 * pole + period_s
    return {"pbm_on": np.asarray([s.controller.type == "pbm" for s in scenarios]),
            "pbm_measured": np.asarray([s.controller.pbm.reference == "measured" for s in scenarios]),
            "pbm_max_drop": col(lambda p: p.reference_decel_limit_mps2) * period_s,
            "pbm_v_set": col(lambda p: p.slip_speed_setpoint_mps),
            "pbm_metered": np.asarray([float(s.controller.pedal_torque_nm) for s in scenarios]),
            "pbm_rise": col(lambda p: p.bias_rise_nm_per_mps_s),     # times e, then the period (pbm.py's order)
            "pbm_bleed": col(lambda p: p.bias_bleed_nm_per_s) * period_s,
            "pbm_kp": col(lambda p: p.proportional_gain_nm_per_mps),
            "pbm_kx": col(lambda p: p.transient_gain_nm_per_mps),
            "pbm_ex": col(lambda p: p.transient_threshold_mps),
            "pbm_b0": (2.0 * zero + period_s) / den, "pbm_b1": (period_s - 2.0 * zero) / den,
            "pbm_a1": (2.0 * pole - period_s) / den}


PBM_STATE = ("pbm_ref", "pbm_bias", "pbm_x", "pbm_y")


def _pbm(b: dict[str, Any], v: np.ndarray, ground: np.ndarray, stepped: np.ndarray, rows: slice) -> np.ndarray:
    """One sample of PBM (controller_node/pbm.py) on the arrays of its `rows`; its state moves only
    where `stepped`."""
    p = {k: b[k][rows] for k in b if k.startswith("pbm_")}
    est = np.where(np.isnan(p["pbm_ref"]), ground, np.maximum(ground, p["pbm_ref"] - p["pbm_max_drop"]))
    ref = np.where(p["pbm_measured"], v, est)
    e = ref - ground - p["pbm_v_set"]
    bias = np.where(e > 0.0, p["pbm_bias"] + p["pbm_rise"] * e * b["period"][rows], p["pbm_bias"] - p["pbm_bleed"])
    bias = _clip(bias, 0.0, p["pbm_metered"])
    over = e - p["pbm_ex"]
    x = bias + p["pbm_kp"] * e + np.where(over > 0.0, p["pbm_kx"] * over, 0.0)
    y = p["pbm_b0"] * x + p["pbm_b1"] * p["pbm_x"] + p["pbm_a1"] * p["pbm_y"]
    u = _clip(p["pbm_metered"] - np.maximum(y, 0.0), 0.0, b["torque_max"][rows])
    # the estimated reference moves only when PBM estimates it
    for key, new in zip(PBM_STATE, (np.where(p["pbm_measured"], p["pbm_ref"], est), bias, x, y)):
        b[key][rows] = np.where(stepped, new, p[key])
    return u


def _control(b: dict[str, Any], sample: int | None) -> np.ndarray:
    """One control sample of every landing: the supervisor (controller_node/supervisor.py) on
    arrays, around ABLF (ablf.py) on the ABLF landings' rows and PBM (pbm.py) on PBM's (the batch
    is ordered by law); the supervisor's `failsafe` and `good` change in `b`. With `sample`, the
    wheel speed is measured with its noise (controller_node/sensors.py)."""
    v, w, last_v = b["v"], b["w"], b["last_v"]
    if sample is not None:
        w = w + b["noise_sd"] * unit_noise_array(b["noise_seed"], sample)
    r = b["m_wh"].radius_m
    overspeed = r * w > v + b["fs_wheel_overspeed_mps"]
    bad = overspeed | (~np.isnan(last_v) & (np.abs(v - last_v) > b["fs_max_speed_step_mps"]))
    failed = _monitor(b, v, w, overspeed)
    # implausible data: FAILSAFE; after it, a run of good samples before the law comes back
    good = np.where(bad, 0.0, np.where(b["failsafe"], b["good"] + 1.0, b["good"]))
    failsafe = bad | (b["failsafe"] & (good < b["fs_recover_samples"]))
    b["good"], b["failsafe"] = good, failsafe
    failsafe &= ~failed         # a failed sensor's degraded brake comes first
    dropout = ~failed & ~failsafe & (v < b["dropout"])
    law = ~failed & ~failsafe & ~dropout
    locked = (v > b["fs_locked_wheel_min_speed_mps"]) & (r * w < (1.0 - b["fs_locked_wheel_slip"]) * v)
    law &= ~locked
    hydroplaning = b["hydroplane_on"] & (r * w < v - b["hydroplane_delta"])   # Supervisor.hydroplaning
    law &= ~hydroplaning
    # the command's mode is OFF (the braked phase's end, abs_hil/analysis/efficiency.py) at the dropout,
    # and where the law itself stops below the stop speed
    b["mode_off"] = dropout | (law & (v < b["v_stop"]))
    law &= v >= b["v_stop"]
    out = np.where(failsafe, b["fs_failsafe_torque_nm"], 0.0)
    n_ablf = int(np.count_nonzero(b["ablf_on"]))
    n_pbm = int(np.count_nonzero(b["pbm_on"]))
    if n_ablf:
        rows = slice(0, n_ablf)
        out[rows] = np.where(law[rows], _ablf(b, v[rows], w[rows], law[rows], rows), out[rows])
    if n_pbm:
        rows = slice(n_ablf, n_ablf + n_pbm)
        vp, ground = v[rows], r[rows] * w[rows]
        out[rows] = np.where(law[rows], _pbm(b, vp, ground, law[rows], rows), out[rows])
    out = np.where(dropout, _ramp_toward(b["last_nm"], b["pedal"], b["ramp_step"]), out)
    out = np.where(failed, _ramp_toward(b["last_nm"], b["failed_nm"], b["ramp_step"]), out)
    b["last_nm"] = out
    return out


def _ablf(b: dict[str, Any], v: Any, w: Any, stepped: np.ndarray, rows: slice) -> np.ndarray:
    """Law (27) on the arrays of its `rows` (controller_node/ablf.py): the surface it knows under the
    wheel by the distance it integrates from V, its target that surface's lambda*, and the slip
    reference moving towards the target at most reference_rate_per_s, fed forward; v and w are
    arrays, through `plant_node.dynamics`' functions typed for floats. Its state moves only where
    `stepped`."""
    ac, ae, wh = (_take_kept(b, k, b[k], rows) for k in ("m_ac", "m_ae", "m_wh"))
    seg, dist, starts = b["abl_seg"][rows], b["abl_dist"][rows], b["m_starts"][rows]
    at = np.arange(seg.size)
    while True:                     # onto the next surface it knows of (AblfController.step's while)
        onto = stepped & (dist >= starts[at, seg + 1])
        if not onto.any():
            break
        seg = seg + onto
    model_mu = _take_kept(b, "m_flat", b["m_flat"].value, b["m_base"][rows] + seg)
    target = np.where(seg == 0, b["lam_star"][rows], model_mu.lambda_star)     # its model tyre's until then
    b["abl_seg"][rows] = seg
    b["abl_dist"][rows] = np.where(stepped, dist + v * b["period"][rows], dist)
    r = wh.radius_m
    with np.errstate(divide="ignore", invalid="ignore"):      # V = 0 only where the law is off
        slip = slip_of(v, r * w)
        # the reference (AblfController._reference): a slip between it and the target becomes it; then
        # one step of at most abl_step towards the target
        held = b["abl_ref"][rows]
        ref = np.where((np.minimum(held, target) < slip) & (slip < np.maximum(held, target)), slip, held)
        most = b["abl_step"][rows]
        step = target - ref
        step = np.where(step > most, most, np.maximum(step, -most))
        ref_next = ref + step
        z = slip - ref
        mu = model_mu.mu(slip)
        forces = dynamics.aero_forces(ae, v)
        load = dynamics.main_gear_load_n(ac, forces, mu)
        dv = dynamics.aircraft_accel_mps2(ac, forces, mu, load)
        wheel_torque = -wh.viscous_drag_nms_per_rad * w + load / ac.main_wheel_count * r * mu
        g = r / (v * wh.inertia_kgm2)                          # g(x), eq. (10)
        f = (1.0 - slip) / v * dv - g * wheel_torque            # f(x), eq. (10)
        f = f - (ref_next - ref) / b["period"][rows]            # the reference's rate, fed forward
        k_b = b["k_b"][rows]
        u = (-f - b["k"][rows] * z * barrier_gain(z, b["k_a"][rows], k_b)) / g     # law (27)
    b["abl_ref"][rows] = np.where(stepped, ref_next, held)
    # beyond the barrier: release, until the slip is back at the reference
    released = (z >= k_b) | (b["ablf_released"][rows] & (z > 0.0))
    b["ablf_released"][rows] = np.where(stepped, released, b["ablf_released"][rows])
    return np.where(released, 0.0, _clip(u, 0.0, b["torque_max"][rows]))


# The W-wheel state a landing carries in the batch, beyond the one-wheel v, w, x (the body, plant.BodyState).
BODY_STATE = ("y_m", "psi", "vl", "r", "ay", "steer", "nose_load")


def _wheel_state(scenarios: Sequence[Scenario], order: Sequence[int], scalar: "ScalarPlants",
                 dt: float) -> dict[str, Any]:
    """The aircraft on its gear (plant.py's `_advance_wheels`), one row per landing, one column per
    wheel in number order: its state, its constants, and each wheel's (and the nose wheel's) surface
    constants. Each landing's scalar plant holds its wheels' surfaces (friction.Runway halves), which
    the arrays copy and which the frame moves on (`_surfaces_of`)."""
    plants = [scalar.at(i) for i in order]
    ac = [p.aircraft for p in plants]
    ae = [p.aero for p in plants]
    st = [p.steering for p in plants]
    col = lambda values: np.asarray([float(v) for v in values])  # noqa: E731
    per_wheel = lambda get: np.asarray([[float(get(q)) for q in p.places] for p in plants])  # noqa: E731
    gears = [q.gear for q in plants[0].places]
    counts = {g: gears.count(g) for g in ("left", "right")}
    out: dict[str, Any] = {
        "ws": np.asarray([p.wheel_speeds_radps for p in plants], dtype=float),
        "xs": per_wheel(lambda q: q.x_m), "ys": per_wheel(lambda q: q.y_m),
        "shares": per_wheel(lambda q: q.static_share), "corner": per_wheel(lambda q: q.cornering_stiffness_per_rad),
        # the lateral load transfer's share per wheel: + on the left gear, - on the right
        "split": np.asarray([[(1.0 / counts["left"]) if g == "left" else (-1.0 / counts["right"]) for g in gears]
                             for _ in plants]),
        **{name: col(getattr(p.body, f) for p in plants) for name, f in zip(BODY_STATE, (
            "lateral_offset_m", "heading_rad", "lateral_speed_mps", "yaw_rate_radps", "lateral_accel_mps2",
            "steer_rad", "nose_load_n"))},
        "kw": col(p.wheel.radius_m * (1.0 / p.wheel.inertia_kgm2) * dt for p in plants),
        "mass": col(a.mass_kg for a in ac), "iz": col(a.yaw_inertia_kgm2 for a in ac),
        "track": col(a.main_gear_track_m for a in ac), "nose_x": col(a.nose_gear_arm_m for a in ac),
        "touch_x": col(-a.main_gear_arm_m for a in ac), "weight": col(a.mass_kg * a.gravity_mps2 for a in ac),
        "lift_k": col(0.5 * a.air_density_kgpm3 * a.lift_coeff * a.lift_area_m2 for a in ae),
        "ky": col(math.radians(q.lateral_gain_deg_per_m) for q in st),
        "kpsi": col(q.heading_gain_deg_per_deg for q in st), "kr": col(q.yaw_rate_gain_deg_per_deg_s for q in st),
        "steer_max": col(math.radians(q.max_angle_deg) for q in st),
        "c_nose": col(q.nose_cornering_stiffness_per_rad for q in st),
        "rudder_per_steer": col(math.radians(q.rudder_max_angle_deg) / math.radians(q.max_angle_deg)
                                if math.radians(q.max_angle_deg) > 0.0 else 0.0 for q in st),
        "cy_r": col(-a.rudder_side_force_coeff_per_rad for a in ae),
        "cn_r": col(-a.rudder_yaw_moment_coeff_per_rad * a.reference_span_m for a in ae),
        "wind": col(p.wind.crosswind_mps for p in plants),
        "half_rho_s": col(0.5 * a.air_density_kgpm3 * a.lift_area_m2 for a in ae),
        "cy": col(a.side_force_coeff_per_rad for a in ae),
        "cn_b": col(a.yaw_moment_coeff_per_rad * a.reference_span_m for a in ae),
        # the farthest a wheel is from the CG along plus across (how far the heading's change moves it)
        "span": np.asarray([max([abs(q.x_m) + abs(q.y_m) for q in p.places] + [abs(p.aircraft.nose_gear_arm_m)])
                            for p in plants]),
        "gears": Shared(tuple([j for j, g in enumerate(gears) if g == side] for side in ("left", "right"))),
    }
    shape = out["ws"].shape
    out.update({k: np.zeros(shape) for k in ("c1", "c2", "c3", "mstar", "lstar", "nxt")})
    out.update(kind=np.zeros(shape, dtype=np.int64), left=np.zeros(shape, dtype=bool),
               nose_mu_star=np.zeros(len(plants)), nose_next=np.zeros(len(plants)),
               nose_left=np.zeros(len(plants), dtype=bool))
    for i, p in enumerate(plants):
        _surfaces_of(out, i, p)
    out["w"] = out["ws"].min(axis=1)        # the slowest wheel, the one the plant reports
    return out


def _surfaces_of(b: dict[str, Any], i: int, plant: Plant, wheels: Sequence[int] | None = None,
                 nose: bool = True) -> None:
    """Row i's surface constants from its plant's surfaces (plant.py's take_curve): each wheel's curve
    (kind 0 eq. (7), 1 Burckhardt; `_curve_constants`), mu*, lambda*, the next segment's start, its half."""
    for j in range(len(plant.surfaces)) if wheels is None else wheels:
        sf = plant.surfaces[j]
        kind, c1, c2, c3 = _curve_constants(sf.curve)
        b["kind"][i, j], b["c1"][i, j], b["c2"][i, j], b["c3"][i, j] = kind, c1, c2, c3
        b["mstar"][i, j], b["lstar"][i, j] = sf.curve.mu_star, sf.curve.lambda_star
        b["nxt"][i, j], b["left"][i, j] = sf.runway.next_start_m(sf.index), sf.half == "left"
    if nose:
        sf = plant._nose
        b["nose_mu_star"][i], b["nose_next"][i] = sf.curve.mu_star, sf.runway.next_start_m(sf.index)
        b["nose_left"][i] = sf.half == "left"


def _integrate_wheels(b: dict[str, Any], steps: int, dt: float, t0_s: float, scalar: "ScalarPlants",
                      scalar_below: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """t_k -> t_k+1 of the aircraft on its gear, the torque held on every brake: `_wheels_frame` on
    arrays, and as `_integrate`, a landing that ends the frame below its stop speed (or every landing
    of a batch smaller than `scalar_below`) landed from the frame's start by its own scalar plant,
    given the frame's starting state (its surfaces moved back where the arrays moved them)."""
    n = b["v"].size
    stopped = np.zeros(n, dtype=bool)
    stop_t, stop_x = np.zeros(n), np.zeros(n)
    t_end = t0_s
    for _ in range(steps):
        t_end += dt
    keys = ("v", "x", "ws") + BODY_STATE
    moved: list[tuple[int, int, str, int]] = []       # (row, wheel or -1 the nose, half, index) before a move
    if n < scalar_below:
        redo = np.arange(n)
        start = {k: b[k] for k in keys}
    else:
        start = {k: b[k].copy() for k in keys}
        _wheels_frame(b, steps, dt, scalar, moved)
        redo = np.flatnonzero(b["v"] < b["v_stop"])
    again = set(int(i) for i in redo)
    if again:       # their surfaces are taken anew below: the frame's curve rows with them
        b.pop("wheels_frame", None)
    for i, j, half, index in reversed(moved):        # the surfaces of the landings landed again, as they were
        if i in again:
            plant = scalar.at(int(b["idx"][i]))
            sf = plant._nose if j < 0 else plant.surfaces[j]
            sf.half, sf.index, sf.runway = half, index, sf.halves[half]
    for i in redo:
        plant = scalar.at(int(b["idx"][i]))
        s, body = plant.state, plant.body
        s.time_s, s.aircraft_speed_mps, s.distance_m = t0_s, float(start["v"][i]), float(start["x"][i])
        (body.lateral_offset_m, body.heading_rad, body.lateral_speed_mps, body.yaw_rate_radps,
         body.lateral_accel_mps2, body.steer_rad, body.nose_load_n) = (float(start[k][i]) for k in BODY_STATE)
        plant.wheel_speeds_radps = start["ws"][i].tolist()
        stopped[i] = plant.advance(float(b["y"][i]), steps)
        b["v"][i], b["x"][i] = s.aircraft_speed_mps, s.distance_m
        for k, value in zip(BODY_STATE, (body.lateral_offset_m, body.heading_rad, body.lateral_speed_mps,
                                         body.yaw_rate_radps, body.lateral_accel_mps2, body.steer_rad,
                                         body.nose_load_n)):
            b[k][i] = value
        b["ws"][i] = plant.wheel_speeds_radps
        _surfaces_of(b, int(i), plant)
        stop_t[i], stop_x[i] = s.time_s, s.distance_m
    b["w"] = b["ws"].min(axis=1)
    b["t"] = np.full(n, t_end)
    return stopped, stop_t, stop_x


def _main_points(x: np.ndarray, y: np.ndarray, cp: np.ndarray, sp: np.ndarray, xs: np.ndarray,
                 ys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Where each main wheel is on the runway (dj along, ej across): plant.py's inlined
    lateral.point_on_runway_m, with cos and sin of the heading given."""
    return (x[:, None] + (xs * (cp - 1.0)[:, None] - ys * sp[:, None]),
            y[:, None] + xs * sp[:, None] + ys * cp[:, None])


def _nose_point(x: np.ndarray, y: np.ndarray, cp: np.ndarray, sp: np.ndarray, nose_x: np.ndarray,
                touch_x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Where the nose wheel is on the runway (along, across), as `_main_points`."""
    return x + (nose_x * cp - touch_x), y + nose_x * sp


class FrameCache:
    """What the frames of a batch make once (buffers, constants): dropped when the batch is compacted or
    when a landing's surfaces are taken again from its scalar plant."""

    def __init__(self, value: Any):
        self.value = value


def _wheels_frame(b: dict[str, Any], steps: int, dt: float, scalar: "ScalarPlants",
                  moved: list[tuple[int, int, str, int]]) -> None:
    """`steps` steps of plant.py's `_advance_wheels` for every landing in place (`_wheels_stepper`'s, made
    once for the batch as it is: its buffers and constants cost a few steps' calls)."""
    cache = b.get("wheels_frame")
    if cache is None:
        cache = b["wheels_frame"] = FrameCache(_wheels_stepper(b, dt))
    cache.value(steps, scalar, moved)


def _wheels_stepper(b: dict[str, Any], dt: float) -> Callable[[int, "ScalarPlants", list], None]:
    """The frame of the batch as it is, frame(steps, scalar, moved): `steps` steps of plant.py's
    `_advance_wheels` for every landing in place, its arithmetic in its order on arrays (the sums over
    wheels wheel by wheel, gear by gear, in the scalar loop's order),
    numpy's arctan2, sin, cos, exp and sqrt standing for math's (equal to the bit on this machine:
    tests/test_engine.py). A wheel onto another surface (along the runway, or across the centreline) is
    moved by its landing's scalar surfaces (_Surfaces.move_to), each move logged in `moved`, and takes
    the curve from the next step on.

    At a few hundred landings numpy's fixed cost per call is most of a step, so the step makes as few
    calls as it can: the wheels' arrays are taken transposed (rows wheels, columns landings), so that a
    landing's value broadcasts against them as it is; values that get the same operation are rows of one
    buffer (made once for the batch), each operation one call on all of them. The nose wheel is one more
    row of the main wheels' side-force arithmetic (its y 0, unbraked: its sqrt(1 - util^2) is 1, its slip
    angle less the steer), so its load, limit and force come out of the same calls; the body's state is
    one (8, n) array (x, y, r, psi, u, v, 1, steer)."""
    sc = b["sc"]
    n, count = b["ws"].shape
    c = count
    left_j, right_j = b["gears"].value
    gears = (left_j, right_j)
    mass, track, nose_x, touch_x = b["mass"], b["track"], b["nose_x"], b["touch_x"]
    weight, hc, dtm = b["weight"], sc.hc, sc.dt_per_m
    steer_max, rudder_per_steer = b["steer_max"], b["rudder_per_steer"]
    wind, half_rho_s = b["wind"], b["half_rho_s"]
    nose_next, nose_left = b["nose_next"], b["nose_left"]
    nxt, left = b["nxt"], b["left"]
    windy = wind != 0.0
    any_wind, all_wind = bool(windy.any()), bool(windy.all())
    neg_steer_max = -steer_max
    atan2, sqrt, cos, sin, exp = np.arctan2, np.sqrt, np.cos, np.sin, np.exp
    maximum, copyto, clip, greater, putmask = np.maximum, np.copyto, _clip, np.greater, np.putmask
    mul, add, sub, div, neg = np.multiply, np.add, np.subtract, np.divide, np.negative
    rows_of = lambda a: np.ascontiguousarray(a.T)  # noqa: E731
    # the frame's constants per wheel row: same-shaped operands take numpy's plain loop (a broadcast
    # one costs about a call more)
    radius, tbt = np.tile(sc.radius_m, (c, 1)), np.empty((c, n))
    # Per wheel row (the nose the last): W = (limit, side force, brake force, w, yaw moment) and
    # K = (mu*, -C, mu), so that K times the loads is (mu* N, -C N, mu N) in one call
    W = np.empty((5, c + 1, n))
    W[3, :c] = b["ws"].T
    ws = W[3, :c]           # in place from here on (the batch's own array is the frame's start, kept)
    K = np.zeros((3, c + 1, n))
    K[1, :c], K[1, c] = -b["corner"].T, -b["c_nose"]
    mu = K[2, :c]
    ab_rows = np.empty((2, c + 1, n))       # (sqrt(1 - util^2), slip angle): the nose's 1, its angle less steer
    ab_rows[0, c] = 1.0
    root, alpha_all = ab_rows[0, :c], ab_rows[1]
    alpha_n = alpha_all[c]
    # (-y, x) per wheel and the nose's (0, nose_x): (u, v) + r (-y, x) is (u - r y, v + r x) in one call
    yx = np.empty((2, c + 1, n))
    yx[0, :c], yx[1, :c], yx[0, c], yx[1, c] = -b["ys"].T, b["xs"].T, 0.0, nose_x
    xy = np.stack([rows_of(b["xs"]), rows_of(b["ys"])])
    # ((shares, mean mu), (moved load, mu_d)): times main and summed, (N_j before the clamp, brake)
    sh = np.empty((2, c + 1, n))
    sh[0, :c] = b["shares"].T
    moved_n, mean_mu, mu_d = sh[1, :c], sh[0, c], sh[1, c]
    split = rows_of(b["split"])
    kwk = np.stack([np.tile(b["kw"], (c, 1)), np.tile(sc.wheel_keep, (c, 1))])   # against (fb, w)
    c1, c2, lstar = np.empty((c, n)), np.empty((c, n)), np.empty((c, n))
    nc2c3 = np.empty((2, c, n))             # (-c2, c3): Burckhardt's two products with lambda in one call
    is_burck = np.empty((c, n), dtype=bool)

    def curves() -> tuple[bool, bool]:
        """The wheels' curve constants into their rows (again after a move), and which kinds there are."""
        kind = b["kind"]
        burck_rows = kind == 1
        is_burck[...] = burck_rows.T
        c1[...], c2[...], lstar[...] = b["c1"].T, b["c2"].T, b["lstar"].T
        nc2c3[0], nc2c3[1] = -b["c2"].T, b["c3"].T
        K[0, :c], K[0, c] = b["mstar"].T, b["nose_mu_star"]
        return bool((kind == 0).any()), bool(burck_rows.any())
    paper, burck = curves()
    # per landing, stacked where the step applies one operation to several: eq. (1)'s load, eq. (4)'s
    # force and the weight less the lift (weight - lift_k u u as (u (-lift_k) + 0) u + weight: the same
    # bits, u > 0) as one polynomial in u, with ab after them; the pilot's gains on (y, r, psi); the
    # aerodynamic coefficients per q S
    k2 = np.stack([sc.load2, sc.force2, -b["lift_k"]])
    k1 = np.stack([sc.load1, sc.force1, np.zeros(n)])
    k0 = np.stack([sc.load0, sc.force0, weight])
    pab = np.empty((4, n))
    pab[3] = sc.ab
    poly, ab_load, force_unlifted = pab[0:3], pab[3::-3], pab[1:3]     # (ab, load_num), (force, weight - lift)
    hc2 = np.stack([hc, -hc])               # (ab + hc mean_mu, load_num - hc mu_d) in one add
    # -(ky y + kpsi psi + kr r) as -ky y + -kpsi psi + -kr r: the same bits (but the sign of a sum that is
    # exactly 0 with terms that are not, which nothing here turns into a number)
    neg_gains = -np.stack([b["ky"], b["kr"], b["kpsi"]])
    aero4 = np.stack([np.stack([b["cy"], b["cn_b"]]), np.stack([b["cy_r"], b["cn_r"]])])   # (beta, rudder) rows
    nose_arm = np.stack([np.ones(n), nose_x])       # the nose's side force and its moment: fn_y (1, nose_x)
    nose_shift = np.stack([touch_x, np.zeros(n)])
    iz_mass = np.stack([b["iz"], mass])
    # the body (x, y, r, psi, u, v, 1, steer): (u, v, 1) r is (u r, v r, r) in one call
    body = np.stack([b["x"], b["y_m"], b["r"], b["psi"], b["v"], b["vl"], np.ones(n), b["steer"]])
    x, y, r, psi, u, vl, _, steer = body
    ang = body[3::4]                        # (psi, steer): their sines and cosines in one call each
    uv1 = body[4:6, None]
    # The rates and loads, g: x', y', r' = mz / iz, psi' = r, u' less du = v r, and u r (v's), each times
    # dt, and du, fy times dtm (rows 0-7: one call); mz; each wheel's load and the nose's (rows 9 to 9 + c);
    # ay = fy / m
    g = np.empty((11 + c, n))
    g[10 + c] = b["ay"]
    q, ay, r_ay, fm = g[:6], g[10 + c], g[2:11 + c:8 + c], g[7:9]
    loads, nose_load = g[9:10 + c], g[9 + c]
    du_nose = g[6:10 + c:3 + c]             # (du before dtm, nose load): force - brake, weight - lift - main
    rates, dt_dtm = g[0:8], np.concatenate([np.full((6, n), dt), np.stack([dtm, dtm])])
    trig = np.empty((4, n))                 # sin, cos of (psi, steer): (sp, ss, cp, cs)
    sp, ss, cp, cs = trig
    sp_cp, cp_sp, ss_cs, sin_ang, cos_ang = trig[0:3:2], trig[2::-2], trig[1::2], trig[0:2], trig[2:4]
    t1, lam = np.empty((c, n)), np.empty((c, n))
    past = np.empty((c, n), dtype=bool)
    over = np.empty((c + 1, n), dtype=bool)
    ryx, un = np.empty((2, c + 1, n)), np.empty((2, c + 1, n))
    uj = un[0, :c]
    bl, smu, mt, t2w = (np.empty((2, c, n)) for _ in range(4))
    nlim, nj_brake = np.empty((c + 1, n)), np.empty((c + 2, n))
    nj_raw, main, brake_main = nj_brake[:c], nj_brake[c + 1], nj_brake[c:c + 2]   # (brake, main) rows c, c + 1
    nj_brake = nj_brake[:c + 1]
    fs_m = W[1:5:3, :c]                     # each wheel's side force and yaw moment
    fs, m_term = W[1], W[4, :c]
    fn = fs[c]
    m = len(left_j)
    block = left_j == list(range(m)) and right_j == list(range(m, c))
    if block:
        # each gear's wheels a block of rows (the usual numbering): the j-th wheel of both gears one view,
        # so that one call adds on both gears
        mu_gears = [smu[0, j::m] for j in range(m)]
        both_gears = [fs_m[:, j::m] for j in range(m)]
        (mu_g0, mu_g1, *mu_g_rest), (both_g0, both_g1, *both_g_rest) = mu_gears, both_gears
    wheel_smu, wheel_both = list(smu[0]), [fs_m[:, j] for j in range(c)]
    gp, gs2 = np.empty((2, n)), np.empty((2, 2, n))
    qs, transfer = np.empty(n), np.empty(n)
    hmm, lb, fnsc, wsc, uv_a, sq, aero, aero2, fm0, uc, vs = (np.empty((2, n)) for _ in range(11))
    fn_s, fn_y = fnsc
    br = np.empty((2, n))                   # (beta, rudder)
    beta, rudder = br
    br1 = br[:, None]
    a4 = np.empty((2, 2, n))
    total = np.empty((2, n))
    gs = np.empty((3, n))
    nose_pt = np.empty((2, n))
    nose_dn, nose_en = nose_pt
    onto_n = np.empty((2, n), dtype=bool)   # along, across

    # every view the steps use, made once (indexing costs about a tenth of a call)
    sh_rows, sh_sums, sh0, sh1, mu_moved = sh[:, :c], sh[:, c], sh[0], sh[1], smu[1]
    lb0, lb1 = lb
    gp0, gp1 = gp
    nj, mstar = loads[:c], K[0, :c]
    w3, w2, limit, fs_fb, fb_w = W[0:3], W[0:2], W[0], W[1:3, :c], W[2:4, :c]
    un0, un1 = un
    mt0, mt1 = mt
    t2w0, t2w1 = t2w
    gs2_left, gs2_right = gs2[:, 0], gs2[:, 1]
    uv, s5, xy_body, y_r_psi, uv_one = body[4:6], body[0:5], body[0:2], body[1:4], body[4:7]
    ua, va = uv_a
    sq0, sq1 = sq
    a4_beta, a4_rudder = a4
    aero_rudder = aero4[1]
    du_raw, du_v, v_new, mz_fy = g[6], g[6:8], g[7], g[8:6:-1]
    uc0, uc1 = uc
    vs0, vs1 = vs
    q0, q1, q5, q_ur_vr_r, q5_rows = q[0], q[1], q[5], q[5:2:-1], q[0:5]
    gs_y, gs_r, gs_psi = gs
    bl0, bl1 = bl
    along_n, across_n = onto_n
    add_reduce, greater_equal, less, not_equal, count_nonzero = (np.add.reduce, np.greater_equal, np.less,
                                                                 np.not_equal, np.count_nonzero)

    def pilot() -> None:
        """lateral.pilot_steering_rad into `steer`: -(ky y + kpsi psi + kr r) within +-steer_max (numpy's clip
        is the scalar's tests but in the sign of a zero where steer_max is 0)."""
        mul(neg_gains, y_r_psi, gs)
        add(gs_y, gs_psi, steer)
        add(steer, gs_r, steer)
        clip(steer, neg_steer_max, steer_max, steer)

    def angles() -> None:
        sin(ang, sin_ang)
        cos(ang, cos_ang)

    def frame(steps: int, scalar: "ScalarPlants", moved: list[tuple[int, int, str, int]]) -> None:
        nonlocal paper, burck
        # the batch's state at the frame's start (its own arrays stay that, kept)
        ws[...] = b["ws"].T
        body[0], body[1], body[2], body[3], body[4], body[5], body[7] = (
            b["x"], b["y_m"], b["r"], b["psi"], b["v"], b["vl"], b["steer"])
        ay[...] = b["ay"]
        tbt[...] = b["y"] * sc.wheel_torque
        pilot()
        angles()
        # The rows whose wheels can reach another surface within the frame: a point of the aircraft moves
        # along or across the runway by less than twice (|u| + |v|) times the frame plus its arm times the
        # heading's change, (|r| + 1 rad/s) times the frame (the yaw rate cannot change by 1 rad/s in a frame).
        frame_s = steps * dt
        reach = 2.0 * (np.abs(u) + np.abs(vl)) * frame_s + b["span"] * (np.abs(r) + 1.0) * frame_s
        dj, ej = _main_points(x, y, cp, sp, b["xs"], b["ys"])
        dn, en = _nose_point(x, y, cp, sp, nose_x, touch_x)
        # the main wheels' and the nose wheel's apart: the nose runs on the centreline, near a split
        # runway's line all the way, and its look is the cheaper
        near = np.flatnonzero(((nxt - dj <= reach[:, None]) | (np.abs(ej) <= reach[:, None])).any(axis=1))
        near_n = (nose_next - dn <= reach) | (np.abs(en) <= reach)
        look_n = bool(near_n.any())
        xs_near, ys_near, nxt_near, left_near = b["xs"][near], b["ys"][near], nxt[near], left[near]
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            for k_step in range(steps):
                mul(u, k2, poly)                                           # M of eq. (1), eq. (2); eq. (4)'s; lift
                add(poly, k1, poly)
                mul(poly, u, poly)
                add(poly, k0, poly)
                mul(mass, ay, transfer)                                     # gear.lateral_load_transfer_n
                mul(transfer, hc, transfer)
                div(transfer, track, transfer)
                mul(transfer, split, moved_n)
                mul(r, yx, ryx)                                            # u - r y_j, v + r x_j
                add(uv1, ryx, un)
                mul(radius, ws, t1)
                sub(uj, t1, t1)
                div(t1, uj, lam)
                # eq. (6), clamped to [0, 1] (numpy's clip differs from the scalar's tests only in the sign of a
                # zero, which no sum or product here turns into a number)
                clip(lam, 0.0, 1.0, lam)
                if paper:                                                   # eq. (7): c1 lj / (c2 + lj lj)
                    mul(lam, lam, t1)
                    add(c2, t1, t1)
                    mul(c1, lam, mu)
                    div(mu, t1, mu)
                if burck:                                                   # c1 (1 - exp(-c2 lj)) - c3 lj
                    mul(nc2c3, lam, bl)
                    exp(bl0, bl0)
                    sub(1.0, bl0, bl0)
                    mul(c1, bl0, bl0)
                    if paper:
                        sub(bl0, bl1, bl0)
                        copyto(mu, bl0, where=is_burck)
                    else:
                        sub(bl0, bl1, mu)
                mul(sh_rows, mu, smu)                                     # sh_j mu_j, mu_j (transfer s_j)
                # gear by gear: equal pairs sum exactly (the scalar's 0.0 + a first term changes only the sign
                # of a zero)
                if block:
                    add(mu_g0, mu_g1, gp)
                    for view in mu_g_rest:
                        add(gp, view, gp)
                    add(gp0, gp1, mean_mu)
                else:
                    part = [wheel_smu[half_j[0]] for half_j in gears]
                    for g, half_j in enumerate(gears):
                        for j in half_j[1:]:
                            part[g] = part[g] + wheel_smu[j]
                    add(part[0], part[1], mean_mu)
                add_reduce(mu_moved, axis=0, out=mu_d)                     # wheel by wheel, in order
                mul(hc2, sh_sums, hmm)                                     # gear.main_gear_load_wheels_n
                add(ab_load, hmm, lb)
                div(lb1, lb0, main)
                mul(sh0, main, nj_brake)                                  # gear.wheel_load_n; sum_i mu_i N_i
                add(nj_brake, sh1, nj_brake)
                maximum(nj_raw, 0.0, out=nj)
                sub(force_unlifted, brake_main, du_nose)                    # force - brake; eq. (1)'s second line
                atan2(un1, un0, alpha_all)                              # lateral.slip_angle_rad, the nose's too
                sub(alpha_n, steer, alpha_n)
                div(mu, mstar, t1)                                       # lateral.braking_utilisation
                greater(lam, lstar, past)
                putmask(t1, past, 1.0)
                mul(t1, t1, t1)
                sub(1.0, t1, t1)
                maximum(t1, 0.0, out=t1)                                    # 0 where the friction is all taken
                sqrt(t1, root)
                mul(K, loads, w3)                                       # mu* N, -C N, mu N
                mul(w2, ab_rows, w2)                                # the limit; lateral.tyre_side_force_n
                # within +-limit, as the scalar's tests: above it the limit, else no less than -limit (the
                # nose's too, whose limit could be negative)
                neg(limit, nlim)
                greater(fs, limit, over)
                maximum(fs, nlim, out=fs)
                putmask(fs, over, limit)
                mul(xy, fs_fb, mt)                                    # x F_y - y F_x, F_x = -mu N:
                add(mt0, mt1, m_term)                                   # x F_y - y (-fb) is x F_y + y fb
                # the side force and the yaw moment summed together, gear by gear in the scalar's order
                if block:
                    add(both_g0, both_g1, gs2)
                    for view in both_g_rest:
                        add(gs2, view, gs2)
                    add(gs2_left, gs2_right, total)                        # (side, moment)
                else:
                    gear_sums = []
                    for half_j in gears:
                        gear_sum = wheel_both[half_j[0]]
                        for j in half_j[1:]:
                            gear_sum = gear_sum + wheel_both[j]
                        gear_sums.append(gear_sum)
                    add(gear_sums[0], gear_sums[1], total)
                mul(fb_w, kwk, t2w)                                   # w + dt dw/dt, eq. (5)
                add(t2w1, t2w0, t1)
                sub(t1, tbt, t1)
                maximum(t1, 0.0, out=ws)
                mul(fn, ss_cs, fnsc)                                        # fn sin(steer) (-fn_x), fn cos(steer)
                mul(steer, rudder_per_steer, rudder)                        # lateral.pilot_rudder_rad
                mul(nose_arm, fn_y, fm)                                     # side + fn_y, moment + nose_x fn_y
                add(total, fm, fm)
                if any_wind:                                                # lateral.crosswind_side_force_and_moment
                    mul(wind, sp_cp, wsc)                                   # ua, va = u - wind sp, v - wind cp
                    sub(uv, wsc, uv_a)
                    atan2(va, ua, beta)
                    mul(uv_a, uv_a, sq)
                    add(sq0, sq1, qs)
                    mul(half_rho_s, qs, qs)
                    mul(qs, aero4, a4)                                      # ((qs cy, qs cn_b), (qs cy_r, qs cn_r))
                    mul(a4, br1, a4)                                        # times (beta, rudder)
                    add(a4_beta, a4_rudder, aero)
                if not all_wind:    # the rudder alone: exactly 0 while the pilot holds no pedal
                    mul(uv, uv, sq)                                         # lateral.rudder_side_force_and_moment
                    add(sq0, sq1, qs)
                    mul(half_rho_s, qs, qs)
                    mul(qs, aero_rudder, aero2)
                    mul(aero2, rudder, aero2)
                    add(fm, aero2, fm0)
                if all_wind:
                    add(fm, aero, fm)
                elif any_wind:
                    add(fm, aero, fm)
                    copyto(fm, fm0, where=~windy)
                else:
                    copyto(fm, fm0)
                sub(du_raw, fn_s, du_raw)                                   # eq. (4): + fn_x, -fn sin(steer)
                # lateral.runway_velocity_mps, lateral.body_accelerations: every rate times dt in one call
                mul(u, cp_sp, uc)                                           # u cp - v sp, u sp + v cp
                mul(vl, sp_cp, vs)
                sub(uc0, vs0, q0)
                add(uc1, vs1, q1)
                div(mz_fy, iz_mass, r_ay)                                   # mz / iz, and ay = fy / m
                mul(uv_one, r, q_ur_vr_r)                                   # u r, v r, r
                mul(rates, dt_dtm, rates)                                   # the rates times dt; du, fy dtm
                sub(v_new, q5, v_new)                                       # v + (fy dtm - u r dt)
                add(uv, du_v, uv)
                add(s5, q5_rows, s5)                                        # x, y, r, psi, u (+ v r dt)
                if k_step + 1 < steps:          # the next step's steer (the last one's stays, the body's)
                    pilot()
                angles()
                moves = False
                # onto another surface: along the runway, or across the centreline (lateral.point_on_runway_m,
                # a main wheel's x being touch_x: exactly x while psi = 0), on the rows near one
                if near.size:
                    dj, ej = _main_points(x[near], y[near], cp[near], sp[near], xs_near, ys_near)
                    onto = (dj >= nxt_near) | ((ej < 0.0) != left_near)
                    if onto.any():
                        for k, j in zip(*np.nonzero(onto)):
                            i = near[k]
                            plant = scalar.at(int(b["idx"][i]))
                            sf = plant.surfaces[j]
                            half, index = sf.half, sf.index
                            if sf.move_to(float(dj[k, j]), float(ej[k, j]), one_step=True):
                                moved.append((int(i), int(j), half, index))
                                _surfaces_of(b, int(i), plant, (int(j),), nose=False)
                                moves = True
                if look_n:
                    # on every row, cheaper than taking the near ones; then only the near ones moved
                    mul(nose_x, cp_sp, nose_pt)                             # x + (nose_x cp - touch_x),
                    sub(nose_pt, nose_shift, nose_pt)                       # y + (nose_x sp - 0)
                    add(xy_body, nose_pt, nose_pt)
                    greater_equal(nose_dn, nose_next, along_n)
                    less(nose_en, 0.0, across_n)
                    not_equal(across_n, nose_left, across_n)
                    found = np.flatnonzero((along_n | across_n) & near_n) if count_nonzero(onto_n) else ()
                    for i in found:
                        plant = scalar.at(int(b["idx"][i]))
                        sf = plant._nose
                        half, index = sf.half, sf.index
                        if sf.move_to(float(nose_dn[i]), float(nose_en[i]), one_step=True):
                            moved.append((int(i), -1, half, index))
                            _surfaces_of(b, int(i), plant, (), nose=True)
                            moves = True
                if moves:
                    paper, burck = curves()
                    nxt_near, left_near = nxt[near], left[near]
        b["ws"] = rows_of(ws)
        for k, value in zip(("x", "y_m", "r", "psi", "v", "vl"), body):
            b[k] = value.copy()
        b["ay"], b["steer"], b["nose_load"] = ay.copy(), steer.copy(), nose_load.copy()
    return frame
