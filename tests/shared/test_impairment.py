from shared.impairment import Impairment, ImpairmentConfig


def run(cfg, n=5000, dt=0.001):
    imp = Impairment(cfg, seed=3)
    out = []
    for i in range(n):
        t = i * dt
        out += [(t, d) for d in imp.submit(t, i.to_bytes(4, "big"))]
        out += [(t, d) for d in imp.due(t)]
    t = n * dt + 100
    out += [(t, d) for d in imp.due(t)]
    return imp, out


def test_perfect_link_passes_everything_at_once():
    imp, out = run(ImpairmentConfig())
    assert len(out) == 5000 and imp.stats.dropped == 0
    assert [int.from_bytes(d, "big") for _, d in out] == list(range(5000))


def test_independent_loss_rate():
    imp, out = run(ImpairmentConfig(loss=0.3))
    assert 0.27 < imp.stats.dropped / 5000 < 0.33
    assert len(out) == 5000 - imp.stats.dropped


def test_bursty_loss_comes_in_runs():
    imp, out = run(ImpairmentConfig(burst_p=0.02, burst_r=0.2, burst_loss=1.0))
    got = {int.from_bytes(d, "big") for _, d in out}
    lost = [i not in got for i in range(5000)]
    runs = sum(1 for i in range(1, 5000) if lost[i] and not lost[i - 1])
    assert imp.stats.dropped > 0
    assert imp.stats.dropped / runs > 3  # mean burst length 1/r = 5


def test_delay_and_jitter_reorder():
    imp, out = run(ImpairmentConfig(delay_ms=100, jitter_ms=30))
    delays = [t - int.from_bytes(d, "big") * 0.001 for t, d in out[:4000]]
    assert 0.08 < sum(delays) / len(delays) < 0.12
    order = [int.from_bytes(d, "big") for _, d in out]
    assert order != sorted(order)


def test_duplicates_and_outage():
    imp, out = run(ImpairmentConfig(duplicate=0.1))
    assert 400 < len(out) - 5000 < 600
    imp, out = run(ImpairmentConfig(outage_start_s=1.0, outage_s=2.0))
    got = sorted(int.from_bytes(d, "big") for _, d in out)
    assert all(not (1000 <= i < 3000) for i in got) and len(got) == 3000
