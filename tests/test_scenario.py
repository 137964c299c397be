"""Scenario loading: every paper value, overrides, and one clear line for bad input."""

import subprocess
import sys
from pathlib import Path

import pytest

from abs_hil.config.scenario import Scenario, load_scenario
from abs_hil.params import ScenarioError, describe

ROOT = Path(__file__).resolve().parent.parent


def test_paper_scenario_holds_tables_1_2_and_section_5():
    s = load_scenario(ROOT / "scenarios/paper.yaml")
    assert (s.aircraft.mass_kg, s.aircraft.main_wheel_count, s.aircraft.cg_height_m) == (15000.0, 4, 2.82)
    assert (s.aircraft.chute_arm_m, s.aircraft.engine_arm_m) == (0.8, 0.23)
    assert (s.aircraft.main_gear_arm_m, s.aircraft.nose_gear_arm_m, s.aircraft.gravity_mps2) == (1.52, 7.67, 9.8)
    a = s.aero
    assert (a.air_density_kgpm3, a.lift_coeff, a.drag_coeff, a.chute_drag_coeff) == (0.155, 0.65, 0.13, 0.85)
    assert (a.drag_area_m2, a.lift_area_m2, a.chute_area_m2) == (38.6, 55.6, 7.5)
    assert (a.engine_speed_coeff_n_per_mps, a.engine_idle_thrust_n) == (1.1, 553.0)
    assert (s.wheel.inertia_kgm2, s.wheel.radius_m, s.wheel.viscous_drag_nms_per_rad) == (12.0, 0.3, 0.01)
    assert (s.tire.mu_star, s.tire.lambda_star) == (0.6, 0.25)
    assert (s.plant.dt_s, s.plant.stop_speed_mps) == (2e-5, 0.1)
    assert (s.initial.aircraft_speed_mps, s.initial.wheel_ground_speed_mps) == (72.0, 72.0)
    c = s.controller
    assert (c.ablf.k_per_s, c.ablf.k_a, c.ablf.k_b, c.torque_max_nm) == (100.0, 0.3, 0.05, 20000.0)
    assert s.deep_slip_threshold == pytest.approx(0.3)
    assert s.name == "paper"


def test_defaults_equal_the_paper_file():
    """The dataclass defaults and the YAML agree, so a key left out means the paper's value; but for
    the low-speed dropout, whose default is the industry's 10 kt and the file the paper's 0.1 m/s."""
    from abs_hil.config.scenario import from_mapping
    from_file = load_scenario(ROOT / "scenarios/paper.yaml").as_dict()
    defaults = from_mapping({}).as_dict()                 # no key given: every dataclass default
    assert from_file["controller"].pop("dropout_speed_mps") == 0.1
    assert defaults["controller"].pop("dropout_speed_mps") == pytest.approx(10 * 1852 / 3600)
    assert from_file == defaults
    assert Scenario().aircraft == load_scenario(ROOT / "scenarios/paper.yaml").aircraft


def test_overrides_and_controller_model_copy():
    s = load_scenario(None, ["controller.type=pbm", "initial.aircraft_speed_mps=60",
                             "initial.wheel_ground_speed_mps=60", "tire.mu_star=0.4"])
    assert s.controller.type == "pbm" and s.initial.aircraft_speed_mps == 60.0
    assert s.tire.mu_star == 0.4
    assert s.controller.model.tire.mu_star == 0.4            # the model copy follows the plant ...
    m = load_scenario(None, ["controller.model.tire.mu_star=0.5", "controller.model.aircraft.mass_kg=16000"])
    assert m.tire.mu_star == 0.6 and m.controller.model.tire.mu_star == 0.5   # ... unless overridden
    assert m.aircraft.mass_kg == 15000.0 and m.controller.model.aircraft.mass_kg == 16000.0
    assert m.controller.model.tire.lambda_star == 0.25


@pytest.mark.parametrize("override,key", [
    (["aircraft.mass_kg=-1"], "aircraft.mass_kg"),
    (["tire.lambda_star=1.2"], "tire.lambda_star"),
    (["tire.lambda_star=0"], "tire.lambda_star"),
    (["controller.ablf.k_b=0"], "controller.ablf.k_b"),
    (["controller.ablf.k_b=-0.1"], "controller.ablf.k_b"),
    (["controller.ablf.k_a=0.2"], "controller.ablf.k_a"),
    (["controller.type=bangbang"], "controller.type"),
    (["aircraft.mas_kg=1"], "aircraft.mas_kg"),
    (["plant.dt_s=fast"], "plant.dt_s"),
    (["aircraft.main_wheel_count=2.5"], "aircraft.main_wheel_count"),
    (["controller.period_s=0.0015"], "controller.period_s"),
    (["initial.wheel_ground_speed_mps=80"], "initial.wheel_ground_speed_mps"),
    (["nosuchsection.x=1"], "nosuchsection"),
    (["controller.model.tire.mu_star=-1"], "controller.model.tire.mu_star"),
])
def test_bad_values_name_their_key(override, key):
    with pytest.raises(ScenarioError) as err:
        load_scenario(None, override)
    assert str(err.value).startswith(key)


def test_malformed_yaml_and_wrong_shapes(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("aircraft:\n  mass_kg: [1,\n")
    with pytest.raises(ScenarioError, match="malformed YAML at line"):
        load_scenario(bad)
    bad.write_text("- 1\n- 2\n")
    with pytest.raises(ScenarioError, match="mapping"):
        load_scenario(bad)
    bad.write_text("aircraft: 3\n")
    with pytest.raises(ScenarioError, match="^aircraft: expected a mapping"):
        load_scenario(bad)
    with pytest.raises(ScenarioError, match="cannot read"):
        load_scenario(tmp_path / "missing.yaml")
    with pytest.raises(ScenarioError, match="expected dotted.key=value"):
        load_scenario(None, ["controller.type"])


def test_every_key_is_documented():
    rows = describe(Scenario)
    assert len(rows) > 40
    undocumented = [k for k, _, doc in rows if not doc and not k.startswith("controller.model.")]
    assert undocumented == []


@pytest.mark.parametrize("args,key", [
    (["--set", "aircraft.mass_kg=-5"], "aircraft.mass_kg"),
    (["--set", "controller.ablf.k_b=0"], "controller.ablf.k_b"),
    (["--set", "bogus.key=1"], "bogus"),
])
def test_cli_refuses_bad_input_with_one_line(args, key, tmp_path):
    proc = subprocess.run([sys.executable, "-m", "abs_hil", "sim", *args, "--out", str(tmp_path / "r")],
                          capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"abs-hil: error: {key}")
    assert "Traceback" not in proc.stderr
    assert not (tmp_path / "r").exists()     # refused before anything ran


def test_off_on_the_command_line_is_the_word_not_false():
    """YAML 1.1 reads off/on/yes/no as booleans; `--set controller.type=off` means the law 'off'."""
    from abs_hil.config.scenario import from_mapping
    assert from_mapping({}, ["controller.type=off"]).controller.type == "off"
    assert from_mapping({}, ["controller.ablf.k_b=0.04"]).controller.ablf.k_b == 0.04
    with pytest.raises(ScenarioError, match="controller.type: expected a string, got False .*quote it"):
        from_mapping({"controller": {"type": False}})
