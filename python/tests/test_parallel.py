"""Sweeps: local threads, a dask LocalCluster of two worker processes, a failed case; the
GIL is released while a model runs."""

import os
import threading
import time

import numpy as np
import pytest

import ergon


def without_wall(summary):
    return summary.drop(columns=["wall_s"])


def test_a_sweep_is_every_combination_in_the_order_of_ergon_sweep(root):
    m = ergon.load(root / "models/spring_chain3.erg")
    summary, results = ergon.sweep(m, {"k": [10, 50], "c": [0.0, 0.5, 1.0]})
    assert list(summary["case"]) == [1, 2, 3, 4, 5, 6]
    assert list(summary["k"]) == [10, 10, 10, 50, 50, 50]
    assert list(summary["c"]) == [0.0, 0.5, 1.0] * 2
    assert list(summary.columns[:5]) == ["case", "k", "c", "status", "message"]
    assert (summary["status"] == "ok").all()
    # Each case is the run simulate() makes with the same values.
    one = m.simulate(params={"k": 50, "c": 0.5})
    assert np.array_equal(results[4].data, one.data)
    assert summary.loc[4, "steps"] == one.stats["steps"]


def test_a_failed_case_is_reported_and_the_others_go_on():
    m = ergon.loads("param a = 1\ncoord x = 0, x' = 1\nT = 1/2*(a - t)*x'^2\nsim stop = 2, print = 0.25\noutput x\n")
    summary, results = ergon.sweep(m, {"a": [3.0, 1.0, 4.0]})
    assert list(summary["status"]) == ["ok", "failed", "ok"]
    assert "t = " in summary.loc[1, "message"]
    assert results[1] is not None and 0 < len(results[1]) < 9


def test_a_dask_cluster_gives_the_local_summary(root):
    distributed = pytest.importorskip("dask.distributed")
    m = ergon.load(root / "models/spring_chain3.erg")
    values = {"k": [10, 50, 100], "c": [0.0, 1.0]}
    local, local_results = ergon.sweep(m, values)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        remote, remote_results = ergon.sweep(m, values, client=client)
        workers = {w for w in client.run(lambda: __import__("os").getpid()).values()}
    assert len(workers) == 2
    assert without_wall(local).equals(without_wall(remote))
    for a, b in zip(local_results, remote_results):
        assert np.array_equal(a.data, b.data)


def best_of(repeats, f):
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - start)
    return best


def test_python_runs_while_a_model_simulates(root):
    # With the GIL held through a run, this thread could not execute one bytecode until the
    # run ended; released, it counts on while the other thread integrates. This does not
    # depend on a free core: the scheduler gives the counting thread its turns either way.
    m = ergon.load(root / "models/nlink.erg")
    done = threading.Event()
    worker = threading.Thread(target=lambda: (m.simulate(stop=100, print_interval=1.0), done.set()))
    counts = 0
    worker.start()
    while not done.is_set():
        counts += 1
        time.sleep(0)
    worker.join()
    assert counts > 100, counts


def test_two_threads_simulate_at_once(root):
    # Two threads take less than 1.5x one. Each figure is the best of several attempts (a
    # slow stretch of the shared machine makes one attempt slow, not all of them), and the
    # pair is measured again when the verdict fails. The figure needs two cores that the
    # machine's other work leaves free: when the load average says they are not, the ratio
    # is reported and not judged (the test above still shows the GIL released).
    m = ergon.load(root / "models/nlink.erg")
    run = lambda: m.simulate(stop=100, print_interval=1.0)  # noqa: E731
    run()

    def two():
        threads = [threading.Thread(target=run) for _ in range(2)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()

    for attempt in range(3):
        one_t = best_of(5, run)
        two_t = best_of(5, two)
        if two_t < 1.5 * one_t:
            break
    verdict = f"one run {one_t:.3f} s, two in parallel {two_t:.3f} s ({two_t / one_t:.2f}x)"
    print(verdict)
    cores = os.cpu_count() or 1
    busy = os.getloadavg()[0]
    if two_t >= 1.5 * one_t and cores - busy < 2:
        pytest.skip(f"{verdict}; load average {busy:.1f} on {cores} cores leaves no two free")
    assert cores >= 2, "two threads in parallel need two cores"
    assert two_t < 1.5 * one_t, verdict
