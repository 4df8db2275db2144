"""Hostile input, round three, from Python and against `baleka serve`: each test reproduces a
defect (docs/reliability.md lists them) and fails without its fix."""
import os
import signal
import socket
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import baleka
from conftest import read_csv, scenario_path

BENCH = "examples/pc_link_bench.yaml"


def stand(tmp_path, duration=2.0):
    p = tmp_path / "stand.yaml"
    p.write_text(textwrap.dedent(f"""\
        name: stand
        duration_s: {duration}
        initial: {{r_m: 0.25, foot_clearance_m: 0.0}}
        controller:
          law: thesis
          table: custom
          phases:
            - {{name: hold, radial: {{ks: 632.8, kd: 15}}, tangential: {{ks: 400, kd: 5}}, r_cmd: 0.25}}
        """))
    return str(p)


# 12. Simulator.set refused the documented key form and took the old one unchecked
# (hold.radial.ks = -1e6 gave F_r = 142,784 N; a NaN gain, 197 rows of NaN).
def test_simulator_set_takes_the_documented_key_and_checks_its_range(tmp_path):
    sim = baleka.Simulator(baleka.load(stand(tmp_path)))
    sim.run_until(0.5)
    sim.set("controller.phases.0.r_cmd", 0.30)
    sim.set("controller.phases.0.radial.ks", 800.0)
    with pytest.raises(ValueError, match="out of range for controller.phases.0.radial.ks"):
        sim.set("controller.phases.0.radial.ks", -1e6)
    with pytest.raises(ValueError, match="input.value: expected a number"):
        sim.set("controller.phases.0.radial.ks", float("nan"))
    with pytest.raises(ValueError, match="radial.ks"):
        sim.set("hold.radial.ks", -1e6)  # the old form, range-checked as the new one
    sim.run_until(2.0)
    # Standing on the new set-point, less the body's weight on the stiffer spring.
    assert sim.r == pytest.approx(0.30 - 1.734 * 9.81 / 800, abs=0.005)
    res = sim.result()
    assert np.isfinite(res.trajectory["f_r"][1:]).all()
    assert max(abs(res.trajectory["f_r"][1:])) < 200
    # The inputs are in what it writes, and `baleka run` of that is the session.
    out = res.write(tmp_path / "session")
    assert "recorded_inputs: inputs.csv" in open(os.path.join(out, "scenario.resolved.yaml")).read()
    again = baleka.run(os.path.join(out, "scenario.resolved.yaml"))
    assert np.array_equal(again.trajectory["r"], res.trajectory["r"], equal_nan=True)


# 13. run_until had no end: run_until(200) on a 0.05 s scenario ran 200 s; step() after the end
# went on past the duration.
def test_run_until_and_step_stop_at_the_run_s_end(tmp_path):
    sim = baleka.Simulator(baleka.load(stand(tmp_path, 0.05)))
    with pytest.raises(ValueError, match="after the run's end"):
        sim.run_until(200)
    sim.run_until(0.05)
    assert sim.done and sim.time == pytest.approx(0.05)
    with pytest.raises(ValueError, match="at its end"):
        sim.step(10)


# 13. Python ignored Ctrl-C: run_many of 8 runs of 60 s answered SIGINT only once all were
# done, and threw them away.
def test_ctrl_c_stops_run_many_promptly(tmp_path):
    script = tmp_path / "many.py"
    script.write_text(textwrap.dedent(f"""\
        import sys, time
        import baleka
        s = baleka.load({scenario_path("jump_table91.yaml")!r}, set={{"duration_s": 60}})
        print("ready", flush=True)
        try:
            baleka.run_many([s] * 8, jobs=2)
            print("finished")
        except KeyboardInterrupt:
            print("interrupted", flush=True)
            sys.exit(130)
        """))
    p = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True,
                         env=dict(os.environ))
    assert p.stdout.readline().strip() == "ready"
    time.sleep(1.0)
    t0 = time.monotonic()
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=60)
    assert time.monotonic() - t0 < 3.0
    assert p.returncode == 130 and "interrupted" in out


# Minor: HopperEnv took actions outside action_space (ks -1e9, r_cmd 5 m) and made NaN
# currents 0 A.
def test_hopper_env_refuses_nan_and_clips_to_its_space(tmp_path):
    env = baleka.HopperEnv(stand(tmp_path), action="virtual_model")
    env.reset(seed=1)
    with pytest.raises(ValueError, match="finite"):
        env.step([0.3, 0, float("nan"), 10, 400, 5])
    _, _, _, _, info = env.step([5.0, 0, -1e9, 10, 400, 5])
    assert info["action_clipped"]
    lo, hi = env.action_space.low, env.action_space.high
    assert info["action"][0] == hi[0] and info["action"][2] == lo[2]
    _, _, _, _, info = env.step([0.3, 0, 600, 10, 400, 5])
    assert not info["action_clipped"]
    cur = baleka.HopperEnv(stand(tmp_path), action="currents")
    cur.reset(seed=1)
    with pytest.raises(ValueError, match="finite"):
        cur.step([float("nan"), 0])


def serve(cli, source, out, *args):
    p = subprocess.Popen([cli, "serve", os.path.join(source, BENCH), "--out", str(out), *args],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    line = p.stdout.readline()
    assert "PC link on" in line, line + p.stderr.read()
    return p, line.split("PC link on ")[1].split(" ")[0]


def rss_peak_mb(pid):
    for line in open(f"/proc/{pid}/status"):
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024
    return 0


# 15. A client flooding serve made it hold about 7 times the bytes: 100 MB over TCP in 2 s gave
# 720 MB of memory. What waits is bounded now; the rest is dropped and counted.
def test_a_flooding_client_leaves_the_server_s_memory_bounded(cli, source, tmp_path):
    p, where = serve(cli, source, tmp_path / "flood", "--tcp", "0", "--quiet",
                     "--set", "duration_s=8")
    _, host, port = where.split(":")  # tcp:HOST:PORT
    try:
        base = rss_peak_mb(p.pid)
        with socket.create_connection((host, int(port))) as c:
            chunk = bytes(range(256)) * 4096  # 1 MiB
            t0 = time.monotonic()
            for _ in range(100):
                c.sendall(chunk)
            sent_s = time.monotonic() - t0
            peak = rss_peak_mb(p.pid)
            p.send_signal(signal.SIGINT)
            out, err = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == 130, err
    assert peak - base < 150, (base, peak, sent_s)
    assert "bytes dropped (sent faster than the link's 500000 baud carries)" in out


# 16. serve exited 0 on SIGINT and SIGTERM; it says 130 and 143 now, with its results written.
def test_serve_exits_143_on_sigterm_with_its_results(cli, source, tmp_path):
    p, _ = serve(cli, source, tmp_path / "term", "--tcp", "0", "--quiet")
    time.sleep(0.5)
    p.send_signal(signal.SIGTERM)
    p.communicate(timeout=30)
    assert p.returncode == 143
    assert (tmp_path / "term" / "trajectory.csv").exists()


# 6. A file that appeared in DIR while serve ran threw the session away (exit 4, no
# DIR.partial). The session is kept in DIR.partial/, with the reason, and exit 2.
def test_a_file_appearing_in_dir_keeps_the_session_in_partial(cli, source, tmp_path):
    out = tmp_path / "busy"
    p, _ = serve(cli, source, out, "--tcp", "0", "--quiet")
    time.sleep(0.3)
    out.mkdir(exist_ok=True)
    (out / "my_notes.txt").write_text("mine")
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=30)
    assert p.returncode == 2, err
    assert "is not a baleka result" in err and "the session is kept in" in err
    assert (tmp_path / "busy.partial" / "trajectory.csv").exists()
    assert (out / "my_notes.txt").read_text() == "mine"
    assert read_csv(tmp_path / "busy.partial" / "trajectory.csv")["t"]
