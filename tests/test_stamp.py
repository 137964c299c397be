"""The commit a result is stamped with (abs_hil/analysis/stamp.py): '+changes' for a changed
checkout, but not for the results that `make docs` has written so far."""

import subprocess

import pytest

from abs_hil.analysis.stamp import commit


def _git(repo, *args):
    subprocess.run(["git", "-C", str(repo), *args], check=True, capture_output=True)


@pytest.fixture
def repo(tmp_path):
    for d in ("docs", "bench", "abs_hil"):
        (tmp_path / d).mkdir()
        (tmp_path / d / "a.txt").write_text("one\n")
    _git(tmp_path, "init", "-q")
    _git(tmp_path, "-c", "user.name=t", "-c", "user.email=t@t", "add", ".")
    _git(tmp_path, "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "first")
    return tmp_path


def test_a_clean_checkout_is_its_commit(repo):
    stamped = commit(repo)
    assert stamped and "+" not in stamped and stamped != "unknown"


def test_results_written_under_docs_and_bench_do_not_count_as_changes(repo):
    head = commit(repo)
    (repo / "docs" / "a.txt").write_text("a figure\n")
    (repo / "bench" / "a.txt").write_text("a bench figure\n")
    assert commit(repo) == head


def test_a_changed_source_file_is_a_change(repo):
    head = commit(repo)
    (repo / "docs" / "a.txt").write_text("a figure\n")
    (repo / "abs_hil" / "a.txt").write_text("changed code\n")
    assert commit(repo) == head + "+changes"
