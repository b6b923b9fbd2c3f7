import numpy as np

from telefmg.driver.timesync import ClockSync, Unwrapper


def test_unwrap_across_the_32_bit_wrap_in_any_chunking():
    values = (np.arange(0, 3 * 2**32, 2**30, dtype=np.int64) + 5) % 2**32
    u = Unwrapper()
    out = np.concatenate([u(values[:3]), u(values[3:4]), u(values[4:])])
    assert (np.diff(out) == 2**30).all()


def test_clock_sync_removes_jitter_and_follows_drift():
    rng = np.random.default_rng(0)
    dev = np.arange(0, 60, 0.01)
    true_host = 1000.0 + dev * (1 + 40e-6)
    arrival = true_host + 0.0005 + rng.exponential(0.003, len(dev))  # latency: positive, jittery
    sync = ClockSync()
    for i in range(0, len(dev), 50):
        sync.update(dev[i : i + 50], arrival[i : i + 50])
    est = sync.to_host(dev[-1000:])
    err = est - true_host[-1000:]
    assert np.abs(err - np.median(err)).max() < 0.001  # de-jittered: within 1 ms of a straight line
    assert np.median(err) < 0.002  # and close to the earliest arrival
    assert np.abs(arrival[-1000:] - true_host[-1000:]).std() > 0.002  # the raw arrivals were not
