"""scripts/same-summaries: the refactor's bit-for-bit comparison of run summaries."""

import importlib.util
from importlib.machinery import SourceFileLoader
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
_loader = SourceFileLoader("same_summaries", str(ROOT / "scripts" / "same-summaries"))
_spec = importlib.util.spec_from_loader("same_summaries", _loader)
same = importlib.util.module_from_spec(_spec)
_loader.exec_module(same)


def test_equal_trees_agree_and_the_wall_clock_is_ignored():
    a = {"study": {"wall_s": 58.7, "threads": 2, "cases": 174}, "runs": [{"x": 0.1}, {"y": [1, 2]}]}
    b = {"study": {"wall_s": 61.0, "threads": 1, "cases": 174}, "runs": [{"x": 0.1}, {"y": [1, 2]}]}
    assert list(same.differences(a, b, 0.0)) == []


def test_the_last_bit_counts_unless_a_tolerance_is_given():
    x = 0.1 + 0.2
    assert list(same.differences({"v": x}, {"v": 0.3}, 0.0)) == [("/v", x, 0.3)]
    assert list(same.differences({"v": x}, {"v": 0.3}, 1e-12)) == []


def test_missing_keys_lengths_and_values_are_named_by_path():
    found = list(same.differences({"a": [1, 2], "b": "x", "c": 1}, {"a": [1], "b": "y"}, 0.0))
    assert ("/a", "2 items", "1 items") in found
    assert ("/b", "x", "y") in found
    assert ("/c", 1, "<missing>") in found


def test_compare_reports_a_changed_file(tmp_path, capsys):
    for name, value in (("base", 1.0), ("new", 2.0)):
        (tmp_path / name / "run").mkdir(parents=True)
        (tmp_path / name / "run" / "summary.json").write_text(f'{{"v": {value}}}')
    assert same.compare(tmp_path / "base", tmp_path / "base", 0.0) == 0
    assert same.compare(tmp_path / "base", tmp_path / "new", 0.0) == 1
    assert "run/summary.json/v: 1.0 -> 2.0" in capsys.readouterr().out
