"""Campaign files: distributions drawn reproducibly, every variant through the scenario loader, bad
input in one line naming the key; a small campaign runs end to end on two processes."""

import json
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from abs_hil.campaign.run import run_campaign, sensitivity
from abs_hil.campaign.spec import draw, read_campaign, scenario_of
from abs_hil.params import ScenarioError

ROOT = Path(__file__).resolve().parent.parent


def _file(tmp_path, text: str) -> Path:
    p = tmp_path / "c.yaml"
    p.write_text(text)
    return p


GRID = """
name: t
n: 50
seed: 7
set: {actuator.model: ideal}
vary:
  initial.aircraft_speed_mps: {uniform: [20, 30]}
  initial.wheel_ground_speed_mps: {same: initial.aircraft_speed_mps}
  aircraft.mass_kg: {normal: [15000, 500]}
  tire.lambda_star: {truncnormal: [0.2, 0.05, 0.15, 0.25]}
  tire.model: {choice: [paper]}
  controller.ablf.k_per_s: {grid: [50, 100]}
"""


def test_draws_are_reproducible_and_in_their_ranges(tmp_path):
    text = GRID
    c = read_campaign(_file(tmp_path, text))
    a, b = draw(c), draw(c)
    assert a == b and len(a) == 100                            # 50 draws times a grid of 2
    assert [v["controller.ablf.k_per_s"] for v in a[:4]] == [50, 100, 50, 100]
    speeds = np.array([v["initial.aircraft_speed_mps"] for v in a])
    assert speeds.min() >= 20 and speeds.max() <= 30
    assert all(v["initial.wheel_ground_speed_mps"] == v["initial.aircraft_speed_mps"] for v in a)
    lam = np.array([v["tire.lambda_star"] for v in a])
    assert lam.min() >= 0.15 and lam.max() <= 0.25
    other = read_campaign(_file(tmp_path, text.replace("seed: 7", "seed: 8")))
    assert draw(other) != a


def test_relative_is_another_keys_value_times_a_factor(tmp_path):
    c = read_campaign(_file(tmp_path, """
vary:
  tire.mu_star: {uniform: [0.4, 0.8]}
  controller.model.tire.mu_star: {relative: [tire.mu_star, 0.9, 1.1]}
"""))
    for v in draw(c, 200):
        assert 0.9 * v["tire.mu_star"] <= v["controller.model.tire.mu_star"] <= 1.1 * v["tire.mu_star"]


@pytest.mark.parametrize("text,line", [
    ("vary: {aircraft.mass_kg: {gauss: [1, 2]}}", "campaign vary.aircraft.mass_kg: unknown distribution 'gauss'"),
    ("vary: {aircraft.mass_kg: {normal: [15000, -3]}}", "standard deviation -3 must be >= 0"),
    ("vary: {aircraft.mass_kg: {uniform: [2, 1]}}", "high 1 is below low 2"),
    ("vary: {aircraft.mass_kg: {uniform: [1]}}", "expected 2 numbers"),
    ("vary: {aircraft.mass_kg: {same: nothing}}", "vary.aircraft.mass_kg.same: 'nothing' is not another key"),
    ("n: 0", "campaign n: 0 must be a whole number >= 1"),
    ("runs: 3", "campaign runs: unknown key"),
    ("vary: {controller.sensors.noise_seed: {draw: -1}}", "vary.controller.sensors.noise_seed.draw: expected an "
                                                          "offset, a whole number >= 0, got -1"),
])
def test_bad_campaigns_are_one_line(tmp_path, text, line):
    with pytest.raises(ScenarioError, match="campaign") as err:
        read_campaign(_file(tmp_path, text))
    assert line in str(err.value)


def test_a_variant_with_an_unknown_key_is_the_loaders_line(tmp_path):
    c = read_campaign(_file(tmp_path, "vary: {aircraft.masss_kg: {uniform: [1, 2]}}"))
    with pytest.raises(ScenarioError, match="aircraft.masss_kg: unknown key"):
        scenario_of(c, draw(c, 1)[0])


def test_draw_gives_each_draw_its_own_number_shared_by_the_grid(tmp_path):
    c = read_campaign(_file(tmp_path, """
n: 3
vary:
  controller.type: {grid: [ablf, pbm]}
  controller.sensors.noise_seed: {draw: 10}
"""))
    assert [(v["controller.type"], v["controller.sensors.noise_seed"]) for v in draw(c)] == [
        ("ablf", 10), ("pbm", 10), ("ablf", 11), ("pbm", 11), ("ablf", 12), ("pbm", 12)]
    assert scenario_of(c, draw(c)[3]).controller.sensors.noise_seed == 11


def test_sensitivity_ranks_what_drives_the_distance():
    rng = np.random.default_rng(1)
    rows = [{"a": a, "b": b, "stop_distance_m": 10 * a + b} for a, b in zip(rng.uniform(0, 1, 200),
                                                                         rng.uniform(0, 1, 200))]
    ranked = sensitivity(rows, ["a", "b"])
    assert [k for k, _ in ranked] == ["a", "b"] and ranked[0][1] > 0.9


@pytest.mark.slow
def test_a_small_campaign_end_to_end(tmp_path):
    path = _file(tmp_path, """
name: small
n: 6
seed: 3
set: {actuator.model: ideal, plant.max_time_s: 10.0}
vary:
  initial.aircraft_speed_mps: {uniform: [15, 25]}
  initial.wheel_ground_speed_mps: {same: initial.aircraft_speed_mps}
  aircraft.mass_kg: {uniform: [12000, 18000]}
""")
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "abs_hil", "campaign", str(path), "--out", str(out), "--jobs", "2"],
                          capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert proc.returncode == 0, proc.stderr
    result = json.loads((out / "campaign.json").read_text())
    assert result["landings"] == 6 and result["stopped_share"] == 1.0
    lines = (out / "landings.csv").read_text().splitlines()
    assert len(lines) == 7 and "stop_distance_m" in lines[0] and "aircraft.mass_kg" in lines[0]
    for name in ("cdf_stop_distance.png", "scatter_sensitivity.png", "slip_worst.png"):
        assert (out / "figures" / name).is_file()
    # the engine's landings are the scalar ones (tests/test_engine.py); here: the run keeps their order
    c = read_campaign(path)
    from abs_hil.rig.sim import run_landing
    first = run_landing(scenario_of(c, draw(c)[0]))
    assert float(lines[1].split(",")[lines[0].split(",").index("stop_time_s")]) == pytest.approx(
        float(first.trace["time_s"][-1]), rel=1e-6)


def test_shipped_campaigns_read_and_draw():
    for name, count in (("robustness", 2000), ("paper-grid", 27), ("split-crosswind", 1000)):
        c = read_campaign(ROOT / "campaigns" / f"{name}.yaml")
        variants = draw(c)
        assert len(variants) == count
        for v in variants:          # every variant is a valid scenario (the loader's checks)
            scenario_of(c, v)


def test_run_campaign_in_process(tmp_path):
    """With an executor given (here one that runs in this process), as a cluster's would be."""
    from concurrent.futures import ThreadPoolExecutor
    c = read_campaign(_file(tmp_path, """
n: 2
set: {actuator.model: ideal, plant.max_time_s: 3.0, initial.aircraft_speed_mps: 10, initial.wheel_ground_speed_mps: 10}
vary: {aircraft.mass_kg: {choice: [12000, 18000]}}
"""))
    with ThreadPoolExecutor(1) as ex:
        r = run_campaign(c, tmp_path / "o", executor=ex)
        s = run_campaign(c, tmp_path / "s", executor=ex, scalar=True)
    assert r["landings"] == 2 and r["stopped_share"] == 1.0
    assert (r["engine"], s["engine"]) == ("vectorised", "scalar")
    assert r["stop_distance_m"] == pytest.approx(s["stop_distance_m"], rel=1e-6)


def test_the_executor_url_is_checked():
    from abs_hil.cli.campaign import cluster_executor
    with pytest.raises(ScenarioError, match="--executor: 'http://x:1' is not dask://HOST:PORT"):
        cluster_executor("http://x:1")


def test_a_campaign_on_a_local_dask_cluster(tmp_path):
    """Only where the optional extra is installed (pip install 'abs-hil[dask]'): the same chunks
    through a dask.distributed executor on loopback."""
    distributed = pytest.importorskip("distributed")
    c = read_campaign(_file(tmp_path, """
n: 2
set: {actuator.model: ideal, plant.max_time_s: 3.0, initial.aircraft_speed_mps: 10, initial.wheel_ground_speed_mps: 10}
vary: {aircraft.mass_kg: {choice: [12000, 18000]}}
"""))
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, host="127.0.0.1", dashboard_address=None) as lc, \
            distributed.Client(lc) as client:
        r = run_campaign(c, tmp_path / "o", executor=client.get_executor())
    assert r["landings"] == 2 and r["stopped_share"] == 1.0


def test_an_interrupted_campaign_keeps_what_has_landed(tmp_path):
    """SIGINT mid-campaign: the chunks stop at their next check, the landings that have ended are
    written (landings.csv, campaign.json marked interrupted), one error line, exit 130."""
    path = _file(tmp_path, """
name: cut
n: 4
set: {actuator.model: ideal, plant.max_time_s: 3000.0}
vary:
  initial.aircraft_speed_mps: {choice: [5.0]}
  initial.wheel_ground_speed_mps: {same: initial.aircraft_speed_mps}
  controller.type: {grid: [ablf, "off"]}     # unbraked, idle thrust keeps it rolling: it never stops
""")
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "abs_hil", "campaign", str(path), "--out", str(out), "--jobs", "2"],
                            stderr=subprocess.PIPE, stdout=subprocess.PIPE, text=True, cwd=ROOT)
    try:
        for line in proc.stderr:            # the progress line that counts the short landings
            if "] 4/8 landings" in line:
                break
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 130, err
    assert err.strip().splitlines()[-1] == "abs-hil: error: interrupted by SIGINT: 4 of 8 landings landed; " \
        "the run folder holds them"
    result = json.loads((out / "campaign.json").read_text())
    assert result["interrupted"] == "interrupted by SIGINT: 4 of 8 landings" and result["landings"] == 4
    rows = (out / "landings.csv").read_text().splitlines()[1:]
    assert len(rows) == 4 and all(",True," in r for r in rows)


def test_a_campaign_varies_a_split_runways_items_and_the_crosswind():
    """A whole number in a key names an item of the base scenario's list (runway.segments): the
    four-wheel campaign's slippery half changes side with every segment of it, and its ice moves."""
    c = read_campaign(ROOT / "campaigns" / "split-crosswind.yaml")
    scenarios = [scenario_of(c, v) for v in draw(c, 12)]
    sides = {tuple(seg.side for seg in s.runway.segments) for s in scenarios}
    assert sides == {("left",) * 3, ("right",) * 3}
    starts = [s.runway.segments[1].from_m for s in scenarios]
    assert all(50.0 <= x <= 300.0 for x in starts) and len(set(starts)) == len(starts) // 2    # one per draw
    assert {s.runway.segments[0].tire.surface for s in scenarios} == {"wet_asphalt", "snow"}
    assert all(s.runway.segments[1].tire.surface == "ice" for s in scenarios)       # the base's, untouched
    winds = [s.wind.crosswind_mps for s in scenarios]
    assert min(winds) < 0.0 < max(winds) and all(abs(w) <= 15.4 for w in winds)


@pytest.mark.parametrize("key,line", [
    ("runway.segments.3.from_m", "campaign runway.segments.3.from_m: runway.segments has items 0 to 2 in the base"),
    ("runway.segments.x.from_m", "not 'x'"),
    ("runway.segments.0.from_m.deep", "runway.segments.0.from_m: is a value, not a section"),
])
def test_a_list_item_the_base_lacks_is_one_line(tmp_path, key, line):
    c = read_campaign(_file(tmp_path, f"base: split_mu\nvary: {{{key}: {{uniform: [1, 2]}}}}"))
    with pytest.raises(ScenarioError) as err:
        scenario_of(c, draw(c, 1)[0])
    assert line in str(err.value)


def test_the_campaign_report_gives_the_track_and_the_excursions():
    """Made-up landings: max |y| percentiles and the share that left the runway; none without the columns."""
    from abs_hil.campaign.run import _figures_of, _lateral_cell
    rows = [{"stop_distance_m": 600.0, "stop_time_s": 17.0, "deep_s": 0.0, "stopped": True,
             "antiskid_efficiency_torque": None, "antiskid_efficiency_slip": None,
             "max_abs_y_m": y, "runway_excursion": y > 20.0} for y in (0.5, 1.0, 2.0, 30.0)]
    x = _figures_of(rows)
    assert x["max_abs_y_m"]["p50"] == pytest.approx(1.5) and x["max_abs_y_m"]["max"] == 30.0
    assert x["runway_excursion_share"] == 0.25
    assert _lateral_cell(x).endswith("/ 30.00; 25.0 %")
    assert _lateral_cell(_figures_of([{k: v for k, v in r.items() if k != "max_abs_y_m"} for r in rows])) == "-"


def test_a_real_time_replay_the_host_stalled_takes_half_the_scale(tmp_path, monkeypatch):
    """A real-time replay that ends in exit 5 (real time not held) is landed again at half the
    scale, at most twice; the tries are kept and named in replay.md. A stand-in rig gives the exit
    codes: the bus path itself is tests/test_rig_vcan.py's."""
    from abs_hil.campaign import replay as replay_mod
    from abs_hil.exit_status import ExitStatus
    from abs_hil.rig import calibration, orchestrator

    c = read_campaign("campaigns/robustness.yaml")
    variant = draw(c, 1)[0]
    worst = {"landing": 0, "stop_time_s": 10.0, "stop_distance_m": 500.0, "max_slip_after_1s": 0.3,
             **{k: variant[k] for k in c.vary}}
    scales: list[float | None] = []

    def rig(scn, run_dir, progress=False, time_scale=None):
        scales.append(None if time_scale is None else time_scale.value)
        stalled = time_scale is not None and time_scale.value > 0.03
        return ({"reason": "real time not held" if stalled else "stopped", "stop_time_s": 10.0,
                 "stop_distance_m": 500.0, "time_scale": None if time_scale is None else time_scale.value},
                ExitStatus.REALTIME_NOT_HELD if stalled else ExitStatus.OK)

    monkeypatch.setattr(orchestrator, "run_rig", rig)
    monkeypatch.setattr(calibration, "resolve_time_scale",
                        lambda scn, work: calibration.TimeScale(0.1, "auto", "calibrated"))
    rows = replay_mod.replay(c, {"worst": [worst]}, 1, tmp_path)
    assert scales == [None, 0.1, 0.05, 0.025]
    real = rows[1]
    assert real["mode"] == "realtime" and not real["flagged"] and real["bus"]["time_scale"] == 0.025
    assert [t["time_scale"] for t in real["tries"]] == [0.1, 0.05]
    assert "at time scale 0.025, real time not held at 0.1 nor 0.05" in (tmp_path / "replay.md").read_text()
    # no further try past RETRIES: a host that stalls every scale leaves the row flagged, exit 5
    scales.clear()
    monkeypatch.setattr(calibration, "resolve_time_scale",
                        lambda scn, work: calibration.TimeScale(0.5, "auto", "calibrated"))
    rows = replay_mod.replay(c, {"worst": [worst]}, 1, tmp_path / "again")
    assert scales == [None, 0.5, 0.25, 0.125]
    assert rows[1]["flagged"] and rows[1]["exit_code"] == ExitStatus.REALTIME_NOT_HELD
