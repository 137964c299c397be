"""`tire.model: table`: the shape-preserving cubic against values worked by hand and its shape
invariants, the table's peak, the CSV file and the scenario loader, and each bad table refused in
one line naming its key."""

import math
import subprocess
import sys
from pathlib import Path
from unittest import mock

import numpy as np
import pytest

from abs_hil.config.scenario import from_mapping, load_scenario
from abs_hil.config.tire_tables import read_table_csv
from abs_hil.params import ScenarioError, build
from controller_node.ablf import AblfController
from plant_node.friction import TableFriction, make_friction
from plant_node.params import TireParams
from plant_node.pchip import Pchip, pchip_peak, pchip_slopes
from plant_node.surfaces import BURCKHARDT, PLATEAU_SHARE

ROOT = Path(__file__).resolve().parent.parent
DRY_CSV = ROOT / "scenarios" / "tables" / "burckhardt_dry.csv"
POINTS = {"slip": [0.0, 0.1, 0.2, 0.5, 1.0], "mu": [0.0, 0.9, 1.0, 0.8, 0.6]}


def _table(**table):
    return build(TireParams, {"model": "table", "table": table}, "tire")


# -- the interpolant -------------------------------------------------------------------------

def test_slopes_and_values_worked_by_hand():
    """x = 0, 1, 2, 3; y = 0, 1, 1, 0. Secants 1, 0, -1: the inner slopes are 0 (a flat secant),
    the end ones the three-point ((2 h0 + h1) d0 - h0 d1) / (h0 + h1) = (3 - 0) / 2 = 1.5. On
    [0, 1] the Hermite cubic is then 1.5 t - 0.5 t^3: 0.6875 at 0.5; on [1, 2] it is 1."""
    x, y = [0.0, 1.0, 2.0, 3.0], [0.0, 1.0, 1.0, 0.0]
    assert list(pchip_slopes(x, y)) == [1.5, 0.0, 0.0, -1.5]
    p = Pchip(x, y)
    assert p(0.5) == pytest.approx(0.6875, rel=1e-15)
    assert p(2.5) == pytest.approx(0.6875, rel=1e-15)
    assert p(1.5) == 1.0


def test_the_weighted_harmonic_mean_by_hand():
    """x = 0, 1, 3; y = 0, 2, 3: h = 1, 2; secants 2, 0.5. Inner slope: w1 = 2 h1 + h0 = 5,
    w2 = h1 + 2 h0 = 4, (w1 + w2) / (w1 / 2 + w2 / 0.5) = 9 / 10.5 = 6/7. Left end: (4*2 - 0.5)/3
    = 2.5; right end: (5*0.5 - 2*2)/3 = -0.5, against its secant's sign, so 0. Then on [0, 1]:
    2.5 t + t^2/7 - 9 t^3/14, 135/112 at 0.5; on [1, 3]: 2 + 6t/7 - 3t^2/28 - t^3/28, 19/7 at 2."""
    x, y = [0.0, 1.0, 3.0], [0.0, 2.0, 3.0]
    assert list(pchip_slopes(x, y)) == pytest.approx([2.5, 6 / 7, 0.0], rel=1e-15)
    p = Pchip(x, y)
    assert p(0.5) == pytest.approx(135 / 112, rel=1e-14)
    assert p(2.0) == pytest.approx(19 / 7, rel=1e-14)


def test_the_end_slope_is_limited_where_the_data_turn():
    """x = 0, 1, 2; y = 0, 1, -9: three-point (3*1 + 10)/2 = 6.5 exceeds 3 secants: 3. And y = 0,
    1, 5: (3 - 4)/2 = -0.5 against the secant's sign: 0."""
    assert pchip_slopes([0.0, 1.0, 2.0], [0.0, 1.0, -9.0])[0] == 3.0
    assert pchip_slopes([0.0, 1.0, 2.0], [0.0, 1.0, 5.0])[0] == 0.0


def test_a_straight_line_stays_straight():
    x = [0.0, 0.1, 0.3, 0.35, 1.0]
    p = Pchip(x, [0.2 + 0.5 * v for v in x])
    assert [p(s) for s in np.linspace(0, 1, 101)] == pytest.approx([0.2 + 0.5 * s for s in np.linspace(0, 1, 101)],
                                                                   rel=1e-14)


def test_outside_the_table_the_end_values_hold():
    p = Pchip([0.1, 0.2, 0.4], [0.3, 0.9, 0.5])
    assert (p(0.0), p(0.05), p(0.4), p(1.0)) == (0.3, 0.3, 0.5, 0.5)


def _shape_violations(x, y, curve, per_piece=400):
    """Where the curve misses a point, leaves the band of a piece's two points, or runs against the
    direction of a monotone piece's data (on a grid of each piece)."""
    bad = [f"misses point {i}" for i, (a, b) in enumerate(zip(x, y)) if curve(a) != b]
    for i in range(len(x) - 1):
        grid = np.linspace(x[i], x[i + 1], per_piece)
        vals = np.array([curve(s) for s in grid])
        lo, hi = min(y[i], y[i + 1]), max(y[i], y[i + 1])
        if vals.min() < lo - 1e-12 or vals.max() > hi + 1e-12:
            bad.append(f"piece {i} leaves [{lo}, {hi}]")
        steps = np.diff(vals) * np.sign(y[i + 1] - y[i])
        if steps.min() < -1e-12:
            bad.append(f"piece {i} is not monotone")
    return bad


def _datasets():
    rng = np.random.default_rng(7)
    c1, c2, c3 = BURCKHARDT["dry_asphalt"]
    burck_x = [0.0, 0.02, 0.05, 0.1, 0.15, 0.17, 0.2, 0.3, 0.6, 1.0]
    yield "burckhardt", burck_x, [c1 * (1 - math.exp(-c2 * s)) - c3 * s for s in burck_x]
    yield "step", [0.0, 0.1, 0.2, 0.3, 0.4, 0.5], [0.0, 0.0, 0.0, 1.0, 1.0, 1.0]
    yield "spike", [0.0, 0.1, 0.11, 0.5, 1.0], [0.0, 1.0, 0.2, 0.2, 0.1]
    for k in range(5):
        x = np.sort(rng.choice(np.linspace(0, 1, 201), size=12, replace=False))
        yield f"random{k}", x.tolist(), rng.uniform(0, 1.5, size=12).tolist()


@pytest.mark.parametrize("name,x,y", list(_datasets()), ids=[d[0] for d in _datasets()])
def test_through_every_point_monotone_on_each_piece_and_never_beyond_its_points(name, x, y):
    assert _shape_violations(x, y, Pchip(x, y)) == []


def test_the_shape_check_catches_an_interpolant_that_overshoots():
    """The same cubic with central-difference slopes (not shape-preserving) overshoots a step: the
    check must say so, or it proves nothing."""
    x, y = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5], [0.0, 0.0, 0.0, 1.0, 1.0, 1.0]
    with mock.patch("plant_node.pchip.pchip_slopes", lambda xs, ys: np.gradient(np.asarray(ys), np.asarray(xs))):
        broken = Pchip(x, y)
    assert any("leaves" in v for v in _shape_violations(x, y, broken))


def test_the_array_values_are_the_scalar_ones():
    p = Pchip(POINTS["slip"], POINTS["mu"])
    s = np.linspace(0.0, 1.0, 1001)
    assert p.values(s).tolist() == [p(v) for v in s]


# -- the peak --------------------------------------------------------------------------------

def test_the_peak_is_the_largest_point_and_nothing_between_points_rises_above_it():
    """Each piece is monotone, so the interpolant's maximum is at a point of the table: on a grid of
    10^5 slips and at every point, nothing exceeds the largest point. With an inner peak (the data
    fall after it) that point is (lambda*, mu*); without, mu* is 99 % of it, reached first at
    lambda*. Always mu(lambda*) == mu*."""
    for name, x, y in _datasets():
        p = Pchip(x, y)
        lam, mu = pchip_peak(p, PLATEAU_SHARE)
        assert p(lam) == mu, name
        grid = np.concatenate([np.linspace(0, 1, 100_001), x])
        values = p.values(grid)
        assert values.max() == max(y), name
        if min(y[y.index(max(y)):]) < max(y):
            assert (lam, mu) == (x[y.index(max(y))], max(y)), name
        else:
            assert mu == pytest.approx(PLATEAU_SHARE * max(y), rel=1e-12), name
            assert values[grid < lam].max() < mu, name


def test_of_two_equal_tops_the_first_is_the_peak():
    assert pchip_peak(Pchip([0.0, 0.1, 0.2, 0.3], [0.0, 1.0, 1.0, 0.5]), PLATEAU_SHARE) == (0.1, 1.0)


def test_a_curve_that_never_falls_takes_the_start_of_its_plateau_on_the_cubic():
    """x = 0, 1, 2; y = 0, 1, 1: no fall after the top, so lambda* is where the cubic reaches 99 %
    of it: 1.5 t - 0.5 t^3 = 0.99, t^3 - 3t + 1.98 = 0, with t = 2 cos(theta): cos(3 theta) = -0.99,
    the root in (0, 1) t = 2 cos((arccos(-0.99) + 4 pi) / 3) = 0.91720; not a point of the table."""
    p = Pchip([0.0, 1.0, 2.0], [0.0, 1.0, 1.0])
    lam, mu = pchip_peak(p, PLATEAU_SHARE)
    assert lam == pytest.approx(2 * math.cos((math.acos(-0.99) + 4 * math.pi) / 3), abs=1e-12)
    assert lam == pytest.approx(0.91720, abs=1e-5)
    assert mu == p(lam) and mu == pytest.approx(0.99, abs=1e-12)


def test_ice_as_a_table_peaks_where_burckhardts_ice_does():
    """Ice sampled (it rises to the end): the plateau rule of the analytic curve, to the table's accuracy."""
    c1, c2, c3 = BURCKHARDT["ice"]
    x = [0.0, 0.002, 0.005, 0.01, 0.015, 0.02, 0.03, 0.05, 0.1, 0.5, 1.0]
    curve = TableFriction(x, [c1 * (1 - math.exp(-c2 * s)) - c3 * s for s in x])
    ice = make_friction(TireParams(model="burckhardt", surface="ice"))
    assert curve.lambda_star not in x
    assert curve.lambda_star == pytest.approx(ice.lambda_star, rel=0.02)
    assert curve.mu(curve.lambda_star) == curve.mu_star == pytest.approx(ice.mu_star, rel=1e-3)


def test_the_shipped_table_is_burckhardts_dry_asphalt_as_its_header_says():
    slip, mu = read_table_csv(DRY_CSV, "t")
    assert slip == [round(0.02 * i, 2) for i in range(16)] + [round(0.1 * i, 1) for i in range(4, 11)]
    c1, c2, c3 = BURCKHARDT["dry_asphalt"]
    assert mu == pytest.approx([c1 * (1 - math.exp(-c2 * s)) - c3 * s for s in slip], abs=5e-5)
    curve = make_friction(load_scenario("dry_table").tire)
    # mu(0.18) = 1.16944 just above mu(0.16) = 1.16934; the analytic peak is at 0.170, mu* 1.1700
    assert (curve.lambda_star, curve.mu_star) == (0.18, 1.1694)


def test_mu_scale_scales_the_points_and_keeps_the_peaks_slip():
    full, half = _table(**POINTS), build(TireParams, {"model": "table", "table": POINTS, "mu_scale": 0.5}, "tire")
    assert half.optimal_slip == full.optimal_slip == 0.2
    assert half.peak_mu == 0.5 and make_friction(half).mu(0.35) == pytest.approx(0.5 * make_friction(full).mu(0.35))
    for tire in (full, half):
        curve = make_friction(tire)
        assert (tire.optimal_slip, tire.peak_mu) == (curve.lambda_star, curve.mu_star)
        assert curve.mu(curve.lambda_star) == curve.mu_star


# -- bad tables, one line naming the key -----------------------------------------------------

@pytest.mark.parametrize("table,key,what", [
    ({"slip": [0.0, 0.3, 0.2], "mu": [0, 1, 0.8]}, "tire.table.slip[2]", "0.2 does not rise above the slip before it"),
    ({"slip": [0.0, 0.2, 0.2], "mu": [0, 1, 0.8]}, "tire.table.slip[2]", "0.2 does not rise above"),
    ({"slip": [0.0, 0.2, 0.5], "mu": [0, -0.1, 0.8]}, "tire.table.mu[1]", "-0.1 is negative"),
    ({"slip": [-0.1, 0.2, 0.5], "mu": [0, 1, 0.8]}, "tire.table.slip[0]", "-0.1 is outside [0, 1]"),
    ({"slip": [0.0, 0.2, 1.5], "mu": [0, 1, 0.8]}, "tire.table.slip[2]", "1.5 is outside [0, 1]"),
    ({"slip": [0.0, 0.2], "mu": [0, 1]}, "tire.table.slip", "2 points: a table needs at least 3"),
    ({"slip": [0.0, 0.2, 0.5], "mu": [0, 1]}, "tire.table.mu", "2 values for 3 slips"),
    ({"mu": [0, 1, 1]}, "tire.table.mu", "3 values for 0 slips"),
    ({"slip": [0.0, 0.2, 0.5], "mu": [0, float("nan"), 1]}, "tire.table.mu[1]", "nan is not a finite number"),
    ({"slip": [0.0, 0.2, 0.5], "mu": [0, 2.5, 1]}, "tire.table.mu[1]", "2.5 is out of range (must be <= 2)"),
    ({"slip": [0.0, 0.2, 0.5], "mu": [0, 0, 0]}, "tire.table.mu", "every value is 0"),
    ({"slip": [0.0, "a", 0.5], "mu": [0, 1, 1]}, "tire.table.slip[1]", "expected a number"),
    ({}, "tire.table", "the table model needs its points"),
], ids=["unsorted", "repeated", "negative-mu", "negative-slip", "slip-above-1", "two-points", "lengths",
        "no-slips", "nan", "mu-above-2", "all-zero", "not-a-number", "no-points"])
def test_a_bad_inline_table_is_refused_naming_its_key(table, key, what):
    with pytest.raises(ScenarioError) as err:
        from_mapping({"tire": {"model": "table", "table": table}})
    text = str(err.value)
    assert "\n" not in text and text.startswith(f"{key}: ") and what in text


def test_a_table_belongs_to_the_table_model_only():
    with pytest.raises(ScenarioError, match=r"^tire.table: only the table model takes a table \(tire.model is bur"):
        from_mapping({"tire": {"model": "burckhardt", "table": POINTS}})
    with pytest.raises(ScenarioError, match="^tire.lambda_star: only the paper model .* from tire.table"):
        from_mapping({"tire": {"model": "table", "table": POINTS, "lambda_star": 0.2}})


def _csv(tmp_path, text, name="t.csv"):
    path = tmp_path / name
    path.write_bytes(text) if isinstance(text, bytes) else path.write_text(text)
    return path


@pytest.mark.parametrize("content,message", [
    (None, "cannot read (No such file or directory)"),
    ("dir", "cannot read (Is a directory)"),
    (b"slip,mu\n0,0\n\xff\xfe,1\n", "cannot read (not a UTF-8 text file)"),
    ("# only a comment\n", "no header row"),
    ("slip,friction\n0,0\n0.1,1\n0.5,0.8\n", "line 1: the header is slip, friction; expected the columns slip, mu"),
    ("slip,mu\n0,0\n0.1,one\n0.5,0.8\n", "line 3: mu 'one' is not a number"),
    ("slip,mu\n0,0\n0.1\n0.5,0.8\n", "line 3: 1 values; expected 2"),
    ("slip,mu\n# at rest\n0,0\n0.3,1\n0.2,0.8\n", "line 5, slip: 0.2 does not rise above the slip before it"),
    ("slip,mu\n0,0\n0.3,-1\n0.5,0.8\n", "line 3, mu: -1.0 is negative"),
    ("slip,mu\n0,0\n0.3,1\n", "2 points: a table needs at least 3"),
])
def test_a_bad_csv_is_refused_naming_the_key_and_the_line(tmp_path, content, message):
    path = tmp_path / "t.csv"
    if content == "dir":
        path.mkdir()
    elif content is not None:
        _csv(tmp_path, content)
    with pytest.raises(ScenarioError) as err:
        from_mapping({"tire": {"model": "table", "table": {"csv_path": str(path)}}})
    text = str(err.value)
    assert "\n" not in text and text.startswith(f"tire.table.csv_path: {path}")
    assert message in text


def test_a_spreadsheets_csv_reads(tmp_path):
    """Excel's "CSV UTF-8": a byte-order mark, CRLF line ends; spaces, the columns in either order."""
    path = _csv(tmp_path, "\ufeffmu , slip\r\n0, 0\r\n0.9 ,0.1\r\n\r\n1.0,0.2\r\n0.8,0.5\r\n0.6,1.0\r\n".encode())
    assert read_table_csv(path, "k") == (POINTS["slip"], POINTS["mu"])


def test_csv_and_inline_points_together_are_refused(tmp_path):
    with pytest.raises(ScenarioError, match="^tire.table.csv_path: give the points inline .* not both"):
        from_mapping({"tire": {"model": "table", "table": {"csv_path": str(DRY_CSV), **POINTS}}})


def test_the_cli_refuses_a_missing_csv_in_one_line(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "abs_hil", "sim", "--set", "tire.model=table", "--set",
                           "tire.table.csv_path=no/such.csv", "--out", str(tmp_path / "r")],
                          capture_output=True, text=True, cwd=tmp_path, timeout=60)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"abs-hil: error: tire.table.csv_path: {tmp_path}/no/such.csv")
    assert not (tmp_path / "r").exists()


# -- the scenario ----------------------------------------------------------------------------

def test_a_csv_path_is_relative_to_its_scenario_file_and_the_loaded_points_are_inline(tmp_path, monkeypatch):
    folder = tmp_path / "scn"
    (folder / "data").mkdir(parents=True)
    _csv(folder / "data", "slip,mu\n0,0\n0.1,0.9\n0.2,1.0\n0.5,0.8\n1.0,0.6\n")
    (folder / "mine.yaml").write_text("tire:\n  model: table\n  table: {csv_path: data/t.csv}\n")
    monkeypatch.chdir(tmp_path)         # not the scenario's folder
    scn = load_scenario(folder / "mine.yaml")
    assert scn.tire.table.slip == tuple(POINTS["slip"]) and scn.tire.table.mu == tuple(POINTS["mu"])
    assert (scn.tire.table.csv_path, scn.tire.table.source) == ("", str(folder / "data" / "t.csv"))
    assert scn.controller.model.tire == scn.tire             # the controller's copy: the same curve
    assert from_mapping(scn.as_dict()) == scn                 # a run folder's scenario.yaml, without the file
    (folder / "data" / "t.csv").unlink()
    assert from_mapping(scn.as_dict()) == scn


def test_the_controllers_table_replaces_the_plants_whole():
    scn = from_mapping({"tire": {"model": "table", "table": POINTS}},
                       ["controller.model.tire.table.slip=[0, 0.05, 1]", "controller.model.tire.table.mu=[0, 1, 0.5]"])
    assert scn.tire.optimal_slip == 0.2 and scn.controller.model.tire.optimal_slip == 0.05
    scn = from_mapping({"tire": {"model": "table", "table": POINTS}},
                       [f"controller.model.tire.table.csv_path={DRY_CSV}"])
    assert scn.controller.model.tire.optimal_slip == 0.18 and scn.tire.optimal_slip == 0.2


def test_a_controller_model_of_another_curve_does_not_copy_the_plants_table():
    """As abs-hil compare --runway's 'fixed' law sets it: the paper's curve against a table runway."""
    scn = from_mapping({"tire": {"model": "table", "table": POINTS}},
                       ["controller.model.tire.model=paper", "controller.model.tire.lambda_star=0.2"])
    assert scn.controller.model.tire.table.slip == () and scn.controller.model.tire.optimal_slip == 0.2
    assert scn.tire.table.slip == tuple(POINTS["slip"])
    with pytest.raises(ScenarioError, match="^controller.model.tire.table: only the table model takes a table"):
        from_mapping({}, ["controller.model.tire.model=burckhardt",
                          f"controller.model.tire.table.slip={POINTS['slip']}",
                          f"controller.model.tire.table.mu={POINTS['mu']}"])


def test_a_runway_segment_takes_a_table_and_the_controller_targets_its_peak(tmp_path):
    scn = from_mapping({"tire": {"model": "burckhardt"},
                        "runway": {"segments": [{"from_m": 100.0, "tire": {"model": "table",
                                                                           "table": {"csv_path": str(DRY_CSV)}}}]}})
    assert scn.runway.segments[0].tire.optimal_slip == 0.18
    ablf = AblfController(scn.controller, 0.1)
    assert [c.lambda_star for c in ablf.runway.curves] == pytest.approx([0.17, 0.18], abs=1e-3)
    with pytest.raises(ScenarioError, match=r"^runway.segments\[0\].tire.table.csv_path: .*cannot read"):
        from_mapping({"runway": {"segments": [{"from_m": 100.0, "tire": {"model": "table",
                                                                         "table": {"csv_path": "nofile.csv"}}}]}})


def test_the_controllers_own_curve_and_the_estimators_first_guess_are_the_tables():
    scn = from_mapping({"tire": {"model": "table", "table": POINTS}},
                       ["controller.knowledge=estimated", "controller.ablf.k_per_s=3000"])
    ablf = AblfController(scn.controller, 0.1)
    assert isinstance(ablf.model.friction, TableFriction) and ablf.lambda_star == 0.2
    assert (ablf.estimator.lambda_star, ablf.estimator.mu_star) == (0.2, 1.0)


def test_the_table_peak_is_checked_against_the_barrier():
    with pytest.raises(ScenarioError, match="^controller.ablf.k_a: 0.3 must exceed lambda\\* = 0.4"):
        from_mapping({"tire": {"model": "table", "table": {"slip": [0, 0.4, 1], "mu": [0, 1, 0.5]}}})


# -- landings --------------------------------------------------------------------------------

@pytest.mark.slow
def test_the_sampled_table_lands_within_half_a_percent_of_burckhardts_dry_asphalt():
    """The paper scenario (ABLF, BLDC actuator) on Burckhardt's dry asphalt, and on the shipped
    table sampled from it. Measured: 10.5172 s / 384.68 m analytic, 10.5204 s / 384.75 m the table
    (+0.03 % / +0.02 %)."""
    from abs_hil.analysis.summary import summarize
    from abs_hil.rig.sim import run_landing
    got = {}
    for name, sets in (("analytic", ["tire.model=burckhardt", "tire.surface=dry_asphalt"]),
                       ("table", ["tire.model=table", f"tire.table.csv_path={DRY_CSV}"])):
        scn = load_scenario("paper", sets)
        landing = run_landing(scn)
        got[name] = summarize(landing.trace, scn, stopped=landing.stopped, source="sim")
        assert got[name]["stopped"]
    for key in ("stop_time_s", "stop_distance_m"):
        assert got["table"][key] == pytest.approx(got["analytic"][key], rel=0.005), key
    assert got["table"]["time_in_region_s"]["deep"] == 0.0


def test_the_plants_inlined_table_is_the_curves_mu_step_by_step():
    """The hot loop keeps the table's piece until the slip leaves it: over a braking that sweeps
    the slip across every piece, its landing equals, to the last bit, one that calls curve.mu."""
    from plant_node.params import AeroParams, AircraftParams, InitialParams, PlantParams, WheelParams
    from plant_node.plant import Plant

    class Called:          # not a TableFriction: the plant calls its mu
        def __init__(self, curve):
            self.curve, self.lambda_star, self.mu_star = curve, curve.lambda_star, curve.mu_star

        def mu(self, slip):
            return self.curve.mu(slip)

    table = make_friction(load_scenario("dry_table").tire)
    plants = [Plant(AircraftParams(), AeroParams(), WheelParams(), TireParams(), PlantParams(),
                    InitialParams(aircraft_speed_mps=40.0, wheel_ground_speed_mps=40.0), friction=f)
              for f in (table, Called(table))]
    slips = set()
    for frame in range(400):
        torque = 6000.0 + 40.0 * frame          # the slip rises through the table to a locked wheel
        states = [(p.advance(torque, 50), p.state) for p in plants]
        assert states[0] == states[1], frame
        slips.add(np.searchsorted(table.breaks, plants[0].outputs().slip))
    assert len(slips) > 15                      # most pieces crossed
