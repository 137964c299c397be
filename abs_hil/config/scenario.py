"""A scenario: every parameter of one landing, loaded from YAML with `--set` overrides.

Top-level sections mirror the rig: the plant's model (aircraft, aero, wheel, tire), its
integration (plant), the touchdown state (initial), the controller, the actuator, and the
bus (can, clock). `controller.model` starts as a copy of the plant's model sections and
takes any overrides on top, to study model mismatch.
"""

from __future__ import annotations

import copy
import importlib.resources
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Mapping

import yaml
from can.util import channel2int

from abs_hil import lazy_asammdf
from abs_hil.config.faults import FaultParams
from abs_hil.config.tire_tables import anchor_csv_paths, inline_csv_tables
from abs_hil.params import ScenarioError, build, param, to_dict
from actuator_node.params import ActuatorParams
from controller_node.channels import check_pairs, default_pairs
from controller_node.params import ControllerParams
from plant_node.gear import wheel_places
from plant_node.params import (
    AeroParams,
    AircraftParams,
    BrakeParams,
    InertialParams,
    InitialParams,
    PlantParams,
    RunwayParams,
    SteeringParams,
    TireParams,
    WheelParams,
    WindParams,
)

MODEL_SECTIONS = ("aircraft", "aero", "wheel", "tire", "runway")
# Shipped in the package; the checkout's scenarios/ is a link to this folder.
SCENARIO_DIR = Path(str(importlib.resources.files("abs_hil") / "data" / "scenarios"))
LOG_FORMATS = ("log", "asc", "blf", "mf4")   # python-can's writers, chosen by can.Logger from the suffix
MDF_INSTALL = "pip install 'abs-hil[mdf]'"   # asammdf: python-can's MF4Writer and `abs-hil export --mf4`


def mdf_installed() -> bool:
    """Whether asammdf is importable, without importing it (the nodes load the scenario too)."""
    return lazy_asammdf.installed()


@dataclass(frozen=True)
class CanParams:
    """The bus every node opens (python-can config files and CAN_* variables still apply)."""
    interface: str = param("socketcan", doc="python-can interface")
    channel: str = param("vcan0", doc="python-can channel")
    bitrate_bps: int = param(1_000_000, gt=0, doc="nominal bitrate, for the bus-load figure")
    data_bitrate_bps: int = param(5_000_000, gt=0, doc="CAN FD data-phase bitrate (per-wheel channels' frames), "
                                  "for adapters that set it and the bus-load figure")
    dbc_path: str = param("", doc="DBC file; empty = dbc/abs_hil.dbc")
    log_formats: tuple[str, ...] = param(("log",), doc="bus logs to record: log (candump), asc, blf, mf4 (ASAM "
                                         "MDF4 of the raw frames, written from the .log after the landing; needs "
                                         "abs-hil[mdf])")

    def check(self, path: str) -> None:
        for fmt in self.log_formats:
            if fmt not in LOG_FORMATS:
                raise ScenarioError(f"{path}.log_formats: {fmt!r} is not one of {', '.join(LOG_FORMATS)}")
        if "log" not in self.log_formats:
            raise ScenarioError(f"{path}.log_formats: must include 'log' (the summary is computed from it)")
        if "mf4" in self.log_formats and not mdf_installed():
            raise ScenarioError(f"{path}.log_formats: mf4 needs asammdf, which is not installed: {MDF_INSTALL}")
        bus_number = channel2int(self.channel)    # what python-can's MF4Writer stores, in one byte
        if "mf4" in self.log_formats and bus_number is not None and not 0 <= bus_number <= 255:
            raise ScenarioError(f"{path}.channel: {self.channel!r} ends in {bus_number}, the MF4's bus channel number "
                                "(log_formats mf4), which must be 0-255")


@dataclass(frozen=True)
class CpuParams:
    """Which CPUs each process of the rig may run on (os.sched_setaffinity); empty: the OS's choice.
    On a host with few cores, a node that keeps its own core is never queued behind another
    (docs/realtime.md)."""
    plant: tuple[int, ...] = param((), doc="CPUs the plant node may run on, e.g. [1]; [] = any")
    controller: tuple[int, ...] = param((), doc="CPUs the controller node may run on; [] = any")
    actuator: tuple[int, ...] = param((), doc="CPUs the actuator node may run on; [] = any")
    recorder: tuple[int, ...] = param((), doc="CPUs the recorder's thread (in abs-hil run) may run on; [] = any")

    def check(self, path: str) -> None:
        for name in ("plant", "controller", "actuator", "recorder"):
            for cpu in getattr(self, name):
                if cpu < 0:
                    raise ScenarioError(f"{path}.{name}: CPU {cpu} is out of range (must be >= 0)")


@dataclass(frozen=True)
class ClockParams:
    """How the nodes keep time. Every period in a scenario is simulated time; in real time the
    nodes pace on a scaled clock (simulated seconds per wall second = time_scale)."""
    mode: str = param("realtime", choices=("realtime", "lockstep"), doc="node pacing")
    time_scale: float | str = param("auto", doc="real time: simulated seconds per wall second (1.0 = real "
                                    "time); auto measures what this machine and bus hold before the landing")
    overrun_policy: str = param("stop", choices=("stop", "continue"), doc="real time: on an overrun, end the run "
                                "(non-zero exit, summary incomplete) or go on and say that real time was not held")
    max_overruns: int = param(20, ge=1, doc="real time: consecutive deadline misses of one node that count as an "
                              "overrun")
    max_lateness_periods: float = param(20.0, gt=0, doc="real time: a node waking later than this many periods "
                                        "after a release is an overrun")
    realtime_priority: int = param(20, ge=0, le=98, doc="real time: SCHED_FIFO priority of the nodes (the "
                                   "recorder runs one below), where the OS permits it; 0 = ordinary scheduling")
    calibration_utilisation: float = param(0.2, gt=0, le=1, doc="time_scale auto: the share of each wall period "
                                           "that one measured lock-step cycle of the whole rig may take (a real-time "
                                           "cycle costs about twice its CPU)")
    calibration_cycles: int = param(300, ge=50, doc="time_scale auto: lock-step cycles measured before the landing")
    calibration_realtime_cycles: int = param(2000, ge=0, le=100000, doc="time_scale auto: real-time cycles at 1.0 "
                                             "that decide whether 1.0 holds (0: never try 1.0)")
    calibration_scales: tuple[float, ...] = param((0.5, 0.25), doc="time_scale auto: where 1.0 is not kept, "
                                                  "these scales are tried in turn, each in a burst as long as "
                                                  "1.0's where twice the lock-step CPU fits its wall period, and "
                                                  "the first that holds is kept; none at or below the "
                                                  "lock-step-sized scale ([] = straight to it)")
    calibration_max_miss_rate: float = param(0.001, ge=0, le=1, doc="time_scale auto: 1.0 is kept when no node "
                                             "missed more than this share of its deadlines in the burst at 1.0")
    calibration_max_p99_lateness_periods: float = param(0.2, gt=0, le=20, doc="time_scale auto: ... and none woke "
                                                        "later than this many periods at p99")
    warmup_cycles: int = param(10, ge=0, le=10000, doc="real time: cycles the plant waits out on its schedule "
                               "before the landing's t = 0, not counted")
    start_lead_periods: float = param(20.0, gt=0, le=100000, doc="real time: the landing's t = 0 is the first "
                                      "release this many periods after the plant is ready (at least the warm-up "
                                      "and one period); a node busy past it is a start-up failure")
    frame_timeout_s: float = param(2.0, gt=0, doc="lock-step: longest wait (wall) for a frame before giving up")
    startup_timeout_s: float = param(60.0, gt=0, doc="longest wait (wall) for the other nodes to come up (a "
                                     "loaded UML guest took more than 15 s to start a node)")
    response_offset: float = param(0.25, gt=0, lt=0.5, doc="real time: controller and actuator cycles start "
                                   "this fraction of a period after their input's first frame")
    feedback_sample: float = param(0.85, gt=0.5, lt=1, doc="real time, plant_feedback answer: the plant reads the "
                                   "torque feedback this fraction of a period after sending its speeds at the "
                                   "latest, then integrates")
    plant_feedback: str = param("auto", choices=("auto", "answer", "latest"), doc="real time: the torque the "
                                "plant integrates a cycle with. answer: the actuator's answer to this cycle's "
                                "speeds, waited for (as lock step and sim: no delay more), so the plant's cycle "
                                "spans the chain; latest: the newest feedback at the release, the answer to the "
                                "last cycle's speeds (one period more of loop delay, as a HIL target samples its "
                                "inputs), so the plant's cycle is its own work; auto: latest at time scale 1.0, "
                                "where the chain does not fit in the plant's period, answer when scaled")
    cpus: CpuParams = param(default_factory=CpuParams)

    def check(self, path: str) -> None:
        if isinstance(self.time_scale, str):
            if self.time_scale != "auto":
                raise ScenarioError(f"{path}.time_scale: {self.time_scale!r} is neither a number nor auto")
        elif not 0 < self.time_scale <= 10:
            raise ScenarioError(f"{path}.time_scale: {self.time_scale!r} is out of range (must be > 0 and <= 10)")
        scales = self.calibration_scales
        if any(not 0 < v < 1 for v in scales) or list(scales) != sorted(set(scales), reverse=True):
            raise ScenarioError(f"{path}.calibration_scales: {list(scales)} must be falling, each > 0 and < 1")


@dataclass(frozen=True)
class E2EParams:
    """Receive checks of every node (AUTOSAR E2E profile 1 style)."""
    timeout_cycles: float = param(3.0, gt=0, doc="a message times out after this many of its cycle times")
    max_delta_counter: int = param(3, ge=1, le=14, doc="counter jumps up to this are OK_SOME_LOST, beyond "
                                   "WRONG_SEQUENCE")


@dataclass(frozen=True)
class Scenario:
    name: str = param("paper", doc="scenario name (run folder, summary)")
    aircraft: AircraftParams = param(default_factory=AircraftParams)
    aero: AeroParams = param(default_factory=AeroParams)
    wheel: WheelParams = param(default_factory=WheelParams)
    tire: TireParams = param(default_factory=TireParams)
    runway: RunwayParams = param(default_factory=RunwayParams)
    plant: PlantParams = param(default_factory=PlantParams)
    initial: InitialParams = param(default_factory=InitialParams)
    steering: SteeringParams = param(default_factory=SteeringParams)
    wind: WindParams = param(default_factory=WindParams)
    brakes: BrakeParams = param(default_factory=BrakeParams)
    inertial: InertialParams = param(default_factory=InertialParams)
    controller: ControllerParams = param(default_factory=ControllerParams)
    actuator: ActuatorParams = param(default_factory=ActuatorParams)
    can: CanParams = param(default_factory=CanParams)
    clock: ClockParams = param(default_factory=ClockParams)
    e2e: E2EParams = param(default_factory=E2EParams)
    faults: tuple[FaultParams, ...] = param((), doc="injected faults (abs_hil/config/faults.py)")

    def check(self, path: str) -> None:
        self._check_channels()
        for key, period in (("controller.period_s", self.controller.period_s),):
            ratio = period / self.plant.frame_period_s
            if ratio < 1.0 - 1e-9 or abs(ratio - round(ratio)) > 1e-6 * ratio:
                raise ScenarioError(f"{key}: {period} is not a whole multiple of plant.frame_period_s "
                                    f"= {self.plant.frame_period_s}")
        if self.controller.reference_speed == "inertial":
            # PLANT_Inertial goes out whenever either output changes: at the faster one's rate
            fastest = max(self.inertial.ground_speed.rate_hz, self.inertial.accel.rate_hz)
            if self.controller.inertial_timeout_s <= 1.0 / fastest:
                raise ScenarioError(f"controller.inertial_timeout_s: {self.controller.inertial_timeout_s} s is not "
                                    f"longer than the inertial reference's sample period, 1 / {fastest} Hz: it "
                                    "would be declared failed between two samples")
        touchdown = self.initial.aircraft_speed_mps
        v1 = self.plant.rto.reject_speed_mps
        if v1 is not None:      # a rejected take-off: it starts slower and brakes from V1
            if v1 <= touchdown:
                raise ScenarioError(f"plant.rto.reject_speed_mps: {v1} m/s must exceed the start speed "
                                    f"initial.aircraft_speed_mps = {touchdown} m/s")
            if self.controller.dropout_speed_mps >= v1:
                raise ScenarioError(f"controller.dropout_speed_mps: {self.controller.dropout_speed_mps} m/s is not "
                                    f"below V1, plant.rto.reject_speed_mps = {v1} m/s: the antiskid would never be on")
        elif self.controller.dropout_speed_mps >= touchdown:
            raise ScenarioError(f"controller.dropout_speed_mps: {self.controller.dropout_speed_mps} m/s is not below "
                                f"the touchdown speed initial.aircraft_speed_mps = {touchdown} m/s: the antiskid "
                                "would never be on")

    def _check_channels(self) -> None:
        """controller.pairs against the aircraft's wheels (controller_node/channels.py)."""
        c = self.controller
        places = wheel_places(self.aircraft, self.wheel)
        problem = check_pairs(c.pairs, len(places), "controller.pairs")
        if problem:
            raise ScenarioError(problem)
        if c.channels == "paired" and not c.pairs and not default_pairs(places):
            raise ScenarioError("controller.pairs: the gears have different wheel counts: list the pairs for "
                                "controller.channels paired")

    @property
    def deep_slip_threshold(self) -> float:
        """k_c = lambda* + k_b, the edge of the deep-slip region (Fig. 3)."""
        return self.tire.optimal_slip + self.controller.ablf.k_b

    def as_dict(self) -> dict:
        return to_dict(self)


# libyaml's parser where PyYAML was built with it (its wheels are), about 9x faster than the pure
# Python one on a scenario; the same SafeLoader constructors and resolver either way.
YAML_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def parse_yaml(text: str) -> Any:
    """yaml.safe_load, through libyaml when it is there."""
    return yaml.load(text, Loader=YAML_LOADER)


def parse_override(text: str) -> tuple[list[str], Any]:
    """'a.b.c=value' -> (['a','b','c'], value parsed as YAML scalar)."""
    if "=" not in text:
        raise ScenarioError(f"--set {text}: expected dotted.key=value")
    key, raw = text.split("=", 1)
    parts = key.strip().split(".")
    if not all(parts):
        raise ScenarioError(f"--set {text}: malformed key {key!r}")
    try:
        value = parse_yaml(raw) if raw.strip() else ""
    except yaml.YAMLError:
        value = raw
    if isinstance(value, bool) and raw.strip().lower() not in ("true", "false"):
        value = raw.strip()        # YAML 1.1 reads off/on/yes/no as booleans: `controller.type=off` means 'off'

    if isinstance(value, str):
        try:
            value = float(value)   # YAML 1.1 reads "2e-3" as a string; a number is meant
        except ValueError:
            pass
    return parts, value


def apply_override(data: dict, parts: list[str], value: Any) -> None:
    node = data
    for i, part in enumerate(parts[:-1]):
        child = node.setdefault(part, {})
        if not isinstance(child, dict):
            raise ScenarioError(f"{'.'.join(parts[:i + 1])}: is a value, not a section")
        node = child
    node[parts[-1]] = value


# Merged as one value, not key by key: the controller's own table replaces the plant's whole.
WHOLE_VALUES = ("table",)


def _merged(base: Any, top: Any) -> Any:
    if isinstance(base, Mapping) and isinstance(top, Mapping):
        out = dict(base)
        for k, v in top.items():
            out[k] = _merged(base.get(k), v) if k in base and k not in WHOLE_VALUES else v
        return out
    return top


def read_yaml(path: Path) -> dict:
    try:
        text = path.read_text()
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot read ({exc.strerror})") from None
    try:
        data = parse_yaml(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or "invalid YAML"
        raise ScenarioError(f"{path}: malformed YAML{where}: {problem}") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ScenarioError(f"{path}: expected a mapping of sections at top level")
    return data


def resolve_path(scenario: str | Path | None) -> Path:
    """A scenario argument: a path, or a bare name under scenarios/ (default: paper)."""
    if scenario is None:
        return SCENARIO_DIR / "paper.yaml"
    p = Path(scenario)
    if not p.exists() and not p.suffix and (SCENARIO_DIR / f"{p}.yaml").exists():
        return SCENARIO_DIR / f"{p}.yaml"
    return p


def from_mapping(mapping: Mapping[str, Any], overrides: Iterable[str] = ()) -> Scenario:
    data: dict[str, Any] = copy.deepcopy(dict(mapping))
    for text in overrides:
        apply_override(data, *parse_override(text))
    controller = data.get("controller")
    if controller is not None and not isinstance(controller, Mapping):
        raise ScenarioError("controller: expected a mapping")
    controller = dict(controller or {})
    model_over = controller.get("model") or {}
    if not isinstance(model_over, Mapping):
        raise ScenarioError("controller.model: expected a mapping")
    # The controller's model copy equals the plant's unless overridden key by key.
    controller["model"] = _merged({k: data.get(k) or {} for k in MODEL_SECTIONS}, model_over)
    tire_over = model_over.get("tire")
    if isinstance(tire_over, Mapping) and tire_over.get("model", "table") != "table" and "table" not in tire_over:
        # the controller's own curve is another model: the plant's table is not its to copy
        model_tire = controller["model"].get("tire")
        if isinstance(model_tire, dict):
            model_tire.pop("table", None)
    data["controller"] = controller
    inline_csv_tables(data)
    return build(Scenario, data)


def read_scenario_file(path: Path) -> dict:
    """A scenario file's data, named after the file unless it names itself, its friction tables'
    CSV paths taken from its folder."""
    data = read_yaml(path)
    data.setdefault("name", path.stem)
    anchor_csv_paths(data, path.parent)
    return data


def load_scenario(scenario: str | Path | None = None, overrides: Iterable[str] = ()) -> Scenario:
    return from_mapping(read_scenario_file(resolve_path(scenario)), overrides)
