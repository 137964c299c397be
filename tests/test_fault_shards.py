"""The fault matrix in shards (`abs-hil faults --shard K/N`, N guests side by side) and their merge."""

import json
import subprocess
import sys

import pytest

from abs_hil.rig.fault_matrix import markdown, matrix, merge_fault_matrices, selected_rows

PERIOD_S = 1e-3


def test_the_shards_share_the_rows_between_them_each_once():
    every = [i for i, _ in selected_rows(PERIOD_S)]
    assert every == list(range(1, len(matrix(PERIOD_S)) + 1))
    for n in (2, 3):
        shares = [[i for i, _ in selected_rows(PERIOD_S, shard=(k, n))] for k in range(1, n + 1)]
        assert sorted(i for s in shares for i in s) == every
        assert max(map(len, shares)) - min(map(len, shares)) <= 1
    # with --only, the shards share what it keeps
    kept = [i for i, _ in selected_rows(PERIOD_S, only=["sensor"])]
    assert kept and len(kept) < len(every)
    halves = [i for k in (1, 2) for i, _ in selected_rows(PERIOD_S, only=["sensor"], shard=(k, 2))]
    assert sorted(halves) == kept


def _row(i: int, name: str, ok: bool = True) -> dict:
    return {"row": i, "fault": name, "detected": True, "detected_by": "controller E2E_TIMEOUTS",
            "detection_latency_s": 0.004, "must_annunciate": ["x"], "failsafe_engaged": False, "annunciated": False,
            "stopped": True, "stop_distance_m": 646.0, "distance_change": 0.0, "mean_decel_mps2": 4.0,
            "mean_decel_share": 1.0, "meets_single_failure_criterion": True, "peak_slip_after_1s": 0.26,
            "deep_slip_s": 0.0, "frames_lost": 0, "frames_rejected": 0, "pass": ok}


def _shard(k: int, rows: list[dict], commit: str = "abc1234", scale: float = 0.1) -> dict:
    return {"scenario": "paper", "frame_period_s": PERIOD_S, "onset_s": 5.0, "shard": [k, 2],
            "stamp": {"commit": commit, "date": "2026-12-18 14:00 UTC",
                      "machine": {"cpu_model": "AMD EPYC", "cores": 2, "os": "Linux 6.1.176",
                                  "environment": "UML guest", "guest_cpus": 1}},
            "time_scale": scale, "time_scale_reason": f"time scale {scale} (auto): shard {k}",
            "fault_free": {"stopped": True, "stop_time_s": 17.75 + k / 100, "stop_distance_m": 646.0,
                           "max_slip_after_1s": 0.261}, "fault_free_events": 1,
            "rows": rows, "interrupted": "", "all_pass": all(r["pass"] for r in rows)}


def test_the_merge_keeps_matrix_order_and_each_shards_scale_and_fault_free_landing():
    one = _shard(1, [_row(1, "a"), _row(3, "c")], scale=0.12)
    two = _shard(2, [_row(2, "b", ok=False), _row(4, "d")], scale=0.09)
    merged = merge_fault_matrices([one, two])
    assert [r["fault"] for r in merged["rows"]] == ["a", "b", "c", "d"]
    assert merged["all_pass"] is False
    assert [s["time_scale"] for s in merged["shards"]] == [0.12, 0.09]
    page = markdown(merged)
    assert "shard 1 of 2: time scale 0.12 (auto): shard 1; fault-free 17.76 s" in page
    assert "shard 2 of 2: time scale 0.09 (auto): shard 2; fault-free 17.77 s" in page
    assert page.count("| FAIL |") == 1 and page.count("| pass |") == 3
    assert merge_fault_matrices([one, _shard(2, [_row(2, "b")])])["all_pass"] is True


def test_shards_of_different_commits_are_not_merged():
    with pytest.raises(ValueError, match="different commits: abc1234 and def5678"):
        merge_fault_matrices([_shard(1, [_row(1, "a")]), _shard(2, [_row(2, "b")], commit="def5678")])


def _cli(*args: str):
    return subprocess.run([sys.executable, "-m", "abs_hil", "faults", *args], capture_output=True, text=True,
                          timeout=120)


def test_a_bad_shard_or_a_folder_without_a_matrix_is_one_line(tmp_path):
    bad = _cli("--shard", "3/2")
    assert bad.returncode == 2 and bad.stderr.strip().count("\n") == 0 and "--shard: '3/2'" in bad.stderr
    empty = _cli("--merge", str(tmp_path))
    assert empty.returncode == 2 and empty.stderr.strip().count("\n") == 0 and "holds no faults.json" in empty.stderr


def test_merge_from_the_command_line_writes_one_matrix(tmp_path):
    for k, rows in ((1, [_row(1, "a")]), (2, [_row(2, "b")])):
        d = tmp_path / f"s{k}"
        d.mkdir()
        (d / "faults.json").write_text(json.dumps(_shard(k, rows)))
    done = _cli("--merge", str(tmp_path / "s1"), str(tmp_path / "s2"), "--out", str(tmp_path / "all"))
    assert done.returncode == 0, done.stderr
    merged = json.loads((tmp_path / "all" / "faults.json").read_text())
    assert [r["fault"] for r in merged["rows"]] == ["a", "b"]
    assert (tmp_path / "all" / "faults.md").read_text() == markdown(merged)
