"""The package installs as a wheel (not editable) with its DBC and scenarios as package data, and
lands a `sim` from a folder outside the checkout."""

import json
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.slow
def test_the_wheel_carries_its_data_and_lands_from_another_folder(tmp_path):
    wheels = tmp_path / "wheels"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--quiet", "-w", str(wheels), str(ROOT)],
                   check=True, timeout=900)
    wheel = next(wheels.glob("abs_hil-*.whl"))
    names = zipfile.ZipFile(wheel).namelist()
    assert "abs_hil/data/abs_hil.dbc" in names and "abs_hil/data/scenarios/paper.yaml" in names
    assert "abs_hil/data/scenarios/tables/burckhardt_dry.csv" in names     # dry_table.yaml's
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True, timeout=300)
    python = venv / "bin" / "python"
    subprocess.run([sys.executable, "-m", "pip", "--python", str(python), "install", "--quiet", "--no-deps",
                    str(wheel)], check=True, timeout=600)
    # The dependencies come from this environment: its site-packages directory alone goes on the
    # fresh venv's path (its .pth files, this checkout's editable hook among them, are not read).
    site = next((venv / "lib").glob("python3*/site-packages"))
    (site / "abs_hil_test_deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    away = tmp_path / "elsewhere"
    away.mkdir()
    where = subprocess.run([str(python), "-c", "import abs_hil, abs_hil.bus.codec as c; c.Codec.load(); "
                            "print(abs_hil.__file__); print(c.DEFAULT_DBC_PATH)"],
                           cwd=away, capture_output=True, text=True, timeout=120)
    assert where.returncode == 0, where.stderr
    module, dbc = where.stdout.split()
    assert Path(module).is_relative_to(site) and Path(dbc).is_relative_to(site)     # not the checkout
    proc = subprocess.run([str(venv / "bin" / "abs-hil"), "sim", "paper", "--out", "run",
                           "--set", "initial.aircraft_speed_mps=10", "--set", "initial.wheel_ground_speed_mps=10"],
                          cwd=away, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((away / "run" / "summary.json").read_text())
    assert summary["stopped"] and summary["scenario"]["name"] == "paper"
