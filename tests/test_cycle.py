"""The plant's frame cycle (plant_node/cycle.py), through a port that records what the cycle asks of it."""

import pytest

from abs_hil.config.scenario import load_scenario
from plant_node.cycle import CycleSchedule, PlantCycle
from plant_node.inertial import InertialReference
from plant_node.plant import make_plant
from plant_node.states import LandingState


class RecordingPort:
    """Every call, as (cycle, name); a constant torque."""

    def __init__(self, torque_nm: float) -> None:
        self.torque_nm = torque_nm
        self.calls: list[tuple[int, str]] = []
        self.k = 0
        self.inertial: list[tuple[int, tuple[float, float]]] = []
        self.times: list[float] = []

    def begin(self, out):
        self.times.append(out.time_s)
        self.calls.append((self.k, "begin"))

    def send_time(self, out, state):
        assert state == LandingState.BRAKING
        self.calls.append((self.k, "time"))

    def send_inertial(self, sample):
        self.inertial.append((self.k, sample))
        self.calls.append((self.k, "inertial"))

    def send_heat(self):
        self.calls.append((self.k, "heat"))

    def release(self, k):
        assert k == self.k
        self.calls.append((k, "release"))

    def send_speeds(self, k, out):
        self.calls.append((k, "speeds"))

    def send_diag(self, out):
        self.calls.append((self.k, "diag"))

    def send_status(self):
        self.calls.append((self.k, "status"))

    def torque(self, k, out):
        self.calls.append((k, "torque"))
        return self.torque_nm

    def end_cycle(self, cycles_run):
        assert cycles_run == self.k + 1
        self.calls.append((self.k, "end"))
        self.k = cycles_run


def land(sets=(), cycles=1200, torque_nm=20000.0, heat_every=500, inertial=False):
    scn = load_scenario(None, list(sets))
    plant = make_plant(scn)
    schedule = CycleSchedule(scn.plant.steps_per_frame, scn.plant.frame_period_s, control_every=2,
                             heat_every=heat_every)
    irs = InertialReference(scn.inertial) if inertial else None
    port = RecordingPort(torque_nm)
    out, ended = PlantCycle(plant, schedule, scn.plant.max_time_s, irs).run(port, max_cycles=cycles)
    return scn, port, out, ended


def test_each_cycle_sends_in_the_bus_order_and_integrates_with_the_ports_torque():
    scn, port, out, ended = land()
    assert ended == "cycle limit" and port.k == 1200
    for k in (0, 1, 250, 1000):
        names = [n for c, n in port.calls if c == k]
        # the frames known before the release go out ahead of it; the torque comes last
        expected = (["begin"] + ["time"] * (k % 10 == 0) + ["heat"] * (k % 500 == 250) + ["release", "speeds"]
                    + ["diag"] * (k % 10 == 0) + ["status"] * (k % 100 == 0) + ["torque", "end"])
        assert names == expected, k
    count = {n: sum(1 for _, m in port.calls if m == n) for n in ("time", "diag", "status", "heat", "speeds")}
    assert count == {"time": 120, "diag": 120, "status": 12, "heat": 2, "speeds": 1200}
    # every cycle's time is k frame periods (the end check sees the cycle after the last too)
    assert port.times == pytest.approx([k * scn.plant.frame_period_s for k in range(1201)], abs=1e-9)
    assert out.time_s == pytest.approx(1200 * scn.plant.frame_period_s)


def test_the_torque_the_port_gives_is_the_torque_the_plant_integrates():
    # the same cycles with a harder brake: the wheel turns slower, the aircraft hardly differs
    _, _, soft, _ = land(torque_nm=5000.0, cycles=300)
    _, _, hard, _ = land(torque_nm=30000.0, cycles=300)
    assert hard.wheel_speed_radps < soft.wheel_speed_radps - 1.0
    # direct: the plant stepped with the constant torque equals the cycle's
    scn = load_scenario(None, [])
    plant = make_plant(scn)
    for _ in range(300):
        plant.advance(5000.0, scn.plant.steps_per_frame)
    assert plant.outputs().wheel_speed_radps == soft.wheel_speed_radps


def test_no_heat_frames_when_no_peer_reads_them():
    _, port, _, _ = land(heat_every=None, cycles=600)
    assert not [c for c in port.calls if c[1] == "heat"]


def test_the_inertial_sample_goes_out_at_the_control_instants_only_when_it_changed():
    # the default inertial reference: ground speed at 20 Hz, acceleration at 50 Hz (plant_node/params.py)
    _, port, _, _ = land(inertial=True, cycles=200)
    cycles = [k for k, _ in port.inertial]
    assert cycles and all(k % 2 == 0 for k in cycles)
    samples = [s for _, s in port.inertial]
    assert all(a != b for a, b in zip(samples, samples[1:]))
    # held between the unit's samples: fewer frames than control instants
    assert len(cycles) < 100


def test_the_cycle_ends_when_the_aircraft_stops():
    scn, port, out, ended = land(sets=["initial.aircraft_speed_mps=3", "initial.wheel_ground_speed_mps=3"],
                                 cycles=None, torque_nm=3000.0)
    assert ended == "stopped" and out.stopped
    assert out.aircraft_speed_mps <= scn.plant.stop_speed_mps
