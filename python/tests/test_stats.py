"""The answering loop's latency statistics: fixed memory whatever the number of samples, and the
percentiles of the samples themselves to 3 significant digits (as the Rust ``LatencyStats``)."""

from __future__ import annotations

import sys
import tracemalloc

import numpy as np
import pytest

from rollout_pilot.loop import LatencyHistogram

N = 1_000_000


def samples(seed: int) -> np.ndarray:
    """A million latencies, ns: a log-normal body around 20 us, a tail to tens of ms, and small
    values (the exact range)."""
    rng = np.random.default_rng(seed)
    v = rng.lognormal(mean=np.log(20_000.0), sigma=0.6, size=N)
    v[rng.integers(0, N, 2000)] *= rng.uniform(10, 2000, 2000)
    v[:100] = rng.integers(0, 3000, 100)
    return np.floor(v).astype(np.int64)


def test_a_million_samples_keep_memory_fixed_and_percentiles_right() -> None:
    v = samples(1)
    h = LatencyHistogram()
    size0 = sys.getsizeof(h.counts)
    values = v.tolist()
    tracemalloc.start()
    before, _ = tracemalloc.get_traced_memory()
    for x in values:
        h.record(x)
    after, _ = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert sys.getsizeof(h.counts) == size0 < 256 * 1024
    assert after - before < 16 * 1024, f"{after - before} bytes kept by {N} records"
    s = h.summary()
    assert s["count"] == N
    for key, q in (("p50_us", 0.5), ("p99_us", 0.99), ("p999_us", 0.999)):
        exact = float(np.quantile(v, q, method="inverted_cdf")) / 1000.0
        # A bucket's highest value: never below the exact percentile, at most 1/1024 above it.
        assert exact <= s[key] <= exact * (1 + 1 / 1024) + 1e-3, (key, s[key], exact)
    assert s["max_us"] == v.max() / 1000.0
    assert s["mean_us"] == pytest.approx(v.mean() / 1000.0, rel=1e-12)


def test_small_values_are_exact_and_large_ones_clamped() -> None:
    h = LatencyHistogram()
    for x in (0, 1, 2, 2047, -5):
        h.record(x)
    assert h.value_at_quantile(0.2) == 0 and h.value_at_quantile(1.0) == 2047
    h.record(10**12)
    assert h.max_ns == LatencyHistogram.LATENCY_MAX_NS
    assert h.value_at_quantile(1.0) == LatencyHistogram.LATENCY_MAX_NS


def test_every_value_falls_in_the_bucket_whose_range_holds_it() -> None:
    H = LatencyHistogram
    top = H.index(H.LATENCY_MAX_NS)
    assert top < H.BUCKETS
    prev = -1
    for i in range(top + 1):
        hi = H.highest(i)
        assert hi > prev and H.index(hi) == i and H.index(prev + 1) == i
        assert hi - prev <= max(1, (prev + 1) / 1024 + 1)
        prev = hi


@pytest.mark.parametrize("v", [0, 1, 2047, 2048, 2049, 123_456_789, LatencyHistogram.LATENCY_MAX_NS])
def test_one_value_is_every_statistic(v: int) -> None:
    # Of one value, every percentile, the maximum and the mean are that value, exactly (the
    # bucket's highest value is capped at the exact maximum).
    h = LatencyHistogram()
    h.record(v)
    s = h.summary()
    assert s == {"count": 1, "p50_us": v / 1000.0, "p99_us": v / 1000.0, "p999_us": v / 1000.0,
                 "max_us": v / 1000.0, "mean_us": v / 1000.0}
    # Nothing recorded: the same fields (a report's reader finds them), all zero, as the Rust
    # LatencySummary::default().
    empty = LatencyHistogram().summary()
    assert sorted(empty) == sorted(s) and not any(empty.values())
