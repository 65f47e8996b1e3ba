"""exo.campaign on Ray (issue 20's backends): a small campaign on a local Ray instance writes
the rows of the rayon backend bit for bit, through the same journal, table and resume.

Ray is pinned in scripts/requirements.txt; the test is skipped (saying so) only where it could
not be installed.
"""

import json
from pathlib import Path

import pytest

import exo

ray = pytest.importorskip("ray", reason="Ray could not be installed here (scripts/requirements.txt pins it)")

ROOT = Path(__file__).resolve().parents[2]
RUNS, SEED = 2, 5


def journal(out: Path):
    """The journal's header and its rows' lines by run index."""
    header, *rows = (out / "runs.jsonl").read_text().splitlines()
    return header, sorted(rows, key=lambda line: json.loads(line)["case"]["index"])


@pytest.fixture(scope="module")
def local_ray():
    """One local Ray instance of 2 CPUs for the module's tests."""
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield
    ray.shutdown()


def test_ray_writes_the_rows_of_rayon(tmp_path, local_ray):
    on_ray = exo.campaign(str(tmp_path / "ray"), runs=RUNS, seed=SEED, backend="ray", root=str(ROOT))
    # Grown by one run: only that one runs (the resume of the rayon backend).
    grown = exo.campaign(str(tmp_path / "ray"), runs=RUNS + 1, seed=SEED, backend="ray", root=str(ROOT))
    assert on_ray["ran"] == RUNS and on_ray["threads"] == 2
    assert grown["ran"] == 1 and grown["runs"] == RUNS + 1
    local = exo.campaign(str(tmp_path / "rayon"), runs=RUNS + 1, seed=SEED, jobs=2, root=str(ROOT))
    assert journal(tmp_path / "ray") == journal(tmp_path / "rayon"), "the same rows, bit for bit"
    assert (tmp_path / "ray" / "runs.parquet").read_bytes() == (tmp_path / "rayon" / "runs.parquet").read_bytes()
    assert grown["outcomes"] == local["outcomes"] and grown["success_rate"] == local["success_rate"]
    _, rows = journal(tmp_path / "ray")
    assert [json.loads(r)["case"]["index"] for r in rows] == list(range(RUNS + 1))


def test_a_run_that_fails_on_ray_is_an_error_row(tmp_path, local_ray):
    # A data root without the motions: every run fails in its Ray task, and each is journalled
    # as an `error` row naming the cause, none dropped.
    empty = tmp_path / "empty_root"
    empty.mkdir()
    summary = exo.campaign(str(tmp_path / "out"), runs=2, seed=SEED, backend="ray", root=str(empty))
    assert summary["outcomes"]["error"] == 2 and summary["runs"] == 2
    _, rows = journal(tmp_path / "out")
    assert [json.loads(r)["outcome"] for r in rows] == ["error", "error"]
    assert all(json.loads(r)["detail"] for r in rows), "each says why"


def test_an_unknown_backend_is_refused(tmp_path):
    with pytest.raises(ValueError, match="backend \"dask\""):
        exo.campaign(str(tmp_path / "x"), runs=1, backend="dask")
