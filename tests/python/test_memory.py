"""Memory stays flat over 1,000 runs (results dropped as they go)."""
import baleka
from conftest import scenario_path


def rss_kib():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise RuntimeError("no VmRSS")


def test_memory_is_flat_over_a_thousand_runs():
    s = baleka.load(scenario_path("spring_damper_ks100.yaml"), set={"duration_s": 0.02})
    for _ in range(100):  # warm up: the model compile cache, numpy, allocator pools
        baleka.run(s).trajectory
    before = rss_kib()
    for _ in range(1000):
        res = baleka.run(s)
        assert len(res.trajectory["t"]) == 4
    grown = rss_kib() - before
    # A leak of one trajectory a run (4 rows of StepSample, ~2 KiB) would be 2 MiB here.
    assert grown < 1024, f"RSS grew {grown} KiB over 1000 runs"
