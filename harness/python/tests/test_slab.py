"""slab: the same bits as `sss slab --json`, on threads, with progress and Ctrl-C."""

import _thread
import threading
import time

import numpy as np
import pytest
import sss_hybrid as sss_py
from conftest import without_seconds

CASES = [
    # (method, extra Python options, the same as command-line options)
    ("mc", {}, []),
    ("hybrid", {}, []),
    ("hybrid-paper", {"g": 0.5, "eta": 1.3}, ["--g", 0.5, "--eta", 1.3]),
    ("hybrid-nearest", {"sigma_s": 2.0, "sigma_a": 0.02}, ["--sigma-s", 2.0, "--sigma-a", 0.02]),
    ("hybrid", {"placement": "nearest", "g": -0.3}, ["--placement", "nearest", "--g", -0.3]),
    ("dipole", {"eta": 1.4}, ["--eta", 1.4]),
    ("mc", {"ratio": 1000.0, "dr": 0.05, "bins": 64}, ["--ratio", 1000, "--dr", 0.05, "--bins", 64]),
    ("hybrid", {"max_events": 3}, ["--max-events", 3]),
]


@pytest.mark.parametrize("method, options, flags", CASES)
def test_slab_is_the_command_lines_json(sss_json, method, options, flags):
    result = sss_py.slab(method, photons=6000, seed=11, **options)
    cli = sss_json("slab", "--method", method, "--photons", 6000, "--seed", 11, *flags)
    assert without_seconds(result.to_dict()) == without_seconds(cli)
    # The arrays hold the same float64 bits as the JSON's numbers.
    for name, key in [("r", "r"), ("R", "R"), ("R_stderr", "R_stderr")]:
        array = getattr(result, name)
        assert array.dtype == np.float64 and array.shape == (len(cli[key]),)
        assert array.tolist() == cli[key]
    for name in ["rd_total", "rd_total_stderr", "specular", "mean_events", "truncated"]:
        assert getattr(result, name) == cli[name]
    assert result.ledger == cli.get("ledger")
    assert result.bands == cli["bands"]
    assert result.method == cli["method"] and result.placement == cli.get("placement")
    assert result.to_json().startswith('{"method":')


def test_threads_do_not_change_the_bits():
    one = sss_py.slab("hybrid-nearest", photons=9000, seed=2, threads=1)
    two = sss_py.slab("hybrid-nearest", photons=9000, seed=2, threads=2)
    every = sss_py.slab("hybrid-nearest", photons=9000, seed=2)
    assert without_seconds(one.to_dict()) == without_seconds(two.to_dict())
    assert without_seconds(one.to_dict()) == without_seconds(every.to_dict())


def test_the_result_object():
    result = sss_py.slab("mc", photons=5000, seed=4, bins=30)
    assert result.method == "mc" and result.method_name == "mc" and result.placement is None
    assert result.photons == 5000 and result.seed == 4 and result.bins == 30
    assert result.r.shape == result.R.shape == result.R_stderr.shape == (30,)
    assert np.all(result.R_stderr >= 0)
    assert result.medium == sss_py.Medium(1 / 101, 100 / 101)
    assert set(result.ledger) >= {"incident", "exited", "absorbed", "dipole", "truncated"}
    assert [b["from"] for b in result.bands] == pytest.approx(
        [f * result.medium.transport_mfp for f in [0.2, 0.5, 1, 2, 3]]
    )
    assert "SlabResult(" in repr(result)
    dipole = sss_py.slab("dipole", photons=1)
    assert dipole.ledger is None and dipole.photons == 0 and dipole.rd_total_stderr == 0


def test_progress_is_reported_and_reaches_the_total():
    calls = []
    sss_py.slab("mc", photons=200_000, seed=1, progress=lambda done, total: calls.append((done, total)))
    assert calls, "the callback was never called"
    assert all(total == 200_000 for _, total in calls)
    assert [d for d, _ in calls] == sorted(d for d, _ in calls)
    assert calls[-1] == (200_000, 200_000)


def test_a_progress_callback_that_raises_stops_the_run():
    def fail(done, total):
        raise RuntimeError("enough")

    started = time.monotonic()
    with pytest.raises(RuntimeError, match="enough"):
        sss_py.slab("mc", photons=10**10, seed=1, progress=fail)
    assert time.monotonic() - started < 5


def test_ctrl_c_raises_keyboard_interrupt_within_a_second():
    fired = []

    def interrupt():
        time.sleep(0.4)
        fired.append(time.monotonic())
        _thread.interrupt_main()

    threading.Thread(target=interrupt, daemon=True).start()
    with pytest.raises(KeyboardInterrupt):
        sss_py.slab("mc", photons=10**12, seed=1, ratio=10_000.0)
    assert fired and time.monotonic() - fired[0] < 1.0


def test_slab_releases_the_interpreter():
    result = {}
    worker = threading.Thread(
        target=lambda: result.setdefault("r", sss_py.slab("mc", photons=400_000, seed=9))
    )
    worker.start()
    ticks = 0
    while worker.is_alive():
        ticks += 1
    worker.join()
    assert result["r"].photons == 400_000
    assert ticks > 1000, f"the main thread ran only {ticks} iterations during the run"
