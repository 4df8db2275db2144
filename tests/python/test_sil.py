"""The rig's own firmware (firmware.backend sil) from Python: `run` and `run_many` on threads,
and `baleka serve` with a real TCP client reading the firmware's own telemetry. They need the
rig's firmware tree (BALEKA_FIRMWARE_DIR) and skip without it; BALEKA_REQUIRE_FIRMWARE=1 makes
them fail instead."""
import os
import subprocess
import time

import pytest

import baleka
from baleka import pclink
from conftest import SOURCE

SESSION = os.path.join(SOURCE, "examples", "sil_pc_session.yaml")


@pytest.fixture
def tree():
    t = os.environ.get("BALEKA_FIRMWARE_DIR", "")
    if not t:
        if os.environ.get("BALEKA_REQUIRE_FIRMWARE"):
            pytest.fail("BALEKA_REQUIRE_FIRMWARE is set but BALEKA_FIRMWARE_DIR is not")
        pytest.skip("BALEKA_FIRMWARE_DIR is not set: no firmware tree")
    return t


def test_run_and_run_many_on_threads_agree_bit_for_bit(tree):
    s = baleka.load(SESSION, set={"firmware.source": tree})
    one = baleka.run(s)
    both = baleka.run_many([s, s], jobs=2)
    # The spring at r = 0.25 m, the leg's weight sagging it: the rig's firmware's pose.
    assert 0.20 < one.metrics["min_leg_radius_m"] < 0.26
    # Its sample-to-actuation latency, 0.4 ms over baleka's own firmware (1.715 ms).
    assert abs(one.metrics["mean_latency_ms"] - 2.115) < 0.05
    for r in both:
        assert r.metrics["min_leg_radius_m"] == one.metrics["min_leg_radius_m"]
        assert r.metrics["mean_latency_ms"] == one.metrics["mean_latency_ms"]


def test_serve_runs_the_rigs_firmware_for_a_real_client(tmp_path, cli, tree):
    scen = tmp_path / "sil_serve.yaml"
    scen.write_text("name: sil_serve\nduration_s: 20\n"
                    "initial: {r_m: 0.30, hip_height_m: 0.6, body_locked: true}\n"
                    f"firmware: {{backend: sil, source: {tree}}}\nmetrics: {{hops: false}}\n")
    ready = tmp_path / "ready"
    p = subprocess.Popen([cli, "serve", str(scen), "--tcp", "0", "--ready-file", str(ready),
                          "--out", str(tmp_path / "out")],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        for _ in range(200):
            if ready.exists() and ready.read_text().strip():
                break
            time.sleep(0.05)
        with pclink.Link(ready.read_text().strip()) as link:
            assert link.read(timeout=10) is not None

            def latest():
                last, t0 = None, time.time()
                while time.time() - t0 < 0.3:
                    t = link.read(timeout=0.05)
                    if t is None:
                        break
                    last = t
                return last

            time.sleep(1.2)  # past the firmware's HAL_Delay(1000): its receive is armed
            latest()
            g = dict(r_cmd=0.25, k_r=1, k_s=1, ks_r=800, kd_r=20, ks_s=300, kd_s=10)
            link.write_enable(**g)
            time.sleep(0.1)
            link.bridge_enable(**g)
            time.sleep(0.1)
            link.start(**g)
            time.sleep(1.0)
            t = latest()
        # The firmware's own telemetry: all six feedback values valid, its log's r near the
        # spring's set-point (the leg's weight sags it a little).
        assert t is not None and t.status == 0x3F
        assert abs(t.r - 0.25) < 0.02
    finally:
        p.terminate()
        out, err = p.communicate(timeout=30)
    assert "bytes to the rig's firmware" in out + err, out + err
