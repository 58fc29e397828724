"""Sweeps on a real Dask cluster: a local scheduler and two worker processes on
127.0.0.1, reached by address through ``planner sweep --scheduler``.

The workers are separate processes that receive each case as pickled data; the
results are checked against ``planner.plan`` of the same cases in this process.
"""

from __future__ import annotations

import csv
import json

import pytest
from sweep_cases import GOALS, ROOT, crash_on_case_one, reference, write_base, write_sweep

import planner
from planner.cli import main
from planner.sweeps.runner import executor_size

distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address="127.0.0.1:0",
                                  silence_logs=40) as c:
        yield c


def test_a_sweep_through_the_scheduler_address_equals_plan(tmp_path, cluster, capsys):
    base = write_base(tmp_path)
    path = write_sweep(tmp_path, {"goal.positions": list(GOALS),
                                  "limits.velocity_scale": [1.0, 0.8]})
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out), "--scheduler",
                 cluster.scheduler_address, "--quiet"]) == 0
    assert capsys.readouterr().out == ""
    with open(out / "results.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [r["case"] for r in rows] == ["0", "1", "2", "3"]
    for row in rows:
        values = {"goal.positions": json.loads(row["goal.positions"]),
                  "limits.velocity_scale": json.loads(row["limits.velocity_scale"])}
        ref = reference(base, values, tmp_path)
        assert ref.success and row["success"] == "true"
        assert float(row["duration"]) == pytest.approx(ref.duration, rel=1e-7)
        assert float(row["worst_usage"]) == pytest.approx(ref.limit_usage.worst, abs=1e-6)
    assert (out / "sweep.png").exists()


def test_the_shipped_map_on_the_cluster_executor(tmp_path, cluster):
    """A few points of the shipped cycle-time map, through a Client's executor, equal
    to the same points planned by ``planner.plan``."""
    path = ROOT / "scenarios" / "sweeps" / "cycle_time_map.yaml"
    fast = {"collocation.scheme": "trapezoidal", "collocation.intervals": 12}
    with distributed.Client(cluster.scheduler_address) as client:
        executor = client.get_executor()
        assert executor_size(executor) == 2  # the cluster's worker threads
        result = planner.sweep(path, tmp_path / "map", executor=executor,
                               cases=[3, 17, 24], overrides=fast)
    rows = {r["case"]: r for r in result.rows}
    assert sorted(rows) == [3, 17, 24]
    base = ROOT / "scenarios" / "table_reach.yaml"
    for i, row in rows.items():
        point = json.loads(row["goal.tool_position"])
        values = {"goal.tool_position": point, "collocation.scheme": "trapezoidal",
                  "collocation.intervals": 12}
        ref = reference(base, values, tmp_path)
        assert row["success"] == ref.success, (i, row["message"], ref.message)
        if ref.success:
            assert row["duration"] == pytest.approx(ref.duration, rel=1e-7)
    assert not rows[3]["success"]  # (0.1, 0, 0.12): on the base axis, not reachable
    assert result.figure is not None and result.figure.exists()


def test_a_lost_dask_worker_is_that_cases_row(tmp_path):
    """A case that kills its worker process: the scheduler gives up on it (no retry
    here) and the case is a ``worker_lost`` row; the nanny restarts the worker and the
    other cases plan."""
    import dask

    write_base(tmp_path)
    path = write_sweep(tmp_path, {"limits.velocity_scale": [1.0, 0.9, 0.8]})
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}), \
            distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                     host="127.0.0.1", dashboard_address="127.0.0.1:0",
                                     silence_logs=50) as one, \
            distributed.Client(one.scheduler_address) as client:
        result = planner.sweep(path, tmp_path / "out", executor=client.get_executor(),
                               task=crash_on_case_one, figure=False)
    status = {r["case"]: (r["success"], r["status"]) for r in result.rows}
    assert status == {0: (True, "solved"), 1: (False, "worker_lost"),
                      2: (True, "solved")}
