"""The PC link with a real client: pyserial on `baleka serve`'s pseudo-terminal, and TCP.

In lock-step every telemetry packet the client reads must be the run's own firmware values for
that cycle (bus.csv's frames, and trajectory.csv's row at the packet's time), r must follow the
commanded r_cmd, bad packets must be counted without harm, and `baleka run` of the recorded
session must reproduce it byte for byte.
"""
import json
import math
import os
import re
import signal
import socket
import struct
import subprocess
import threading
import time

import pytest
import serial

from baleka import kinematics, pclink
from conftest import as_float, read_csv

BENCH = "examples/pc_link_bench.yaml"
GAINS = dict(k_r=1.0, k_s=1.0, ks_r=800.0, kd_r=20.0, ks_s=300.0, kd_s=10.0)


def f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


_servers = []


@pytest.fixture(autouse=True)
def _no_server_left():
    # A failed test must not leave its server waiting for a client (lock-step waits forever).
    yield
    while _servers:
        p = _servers.pop()
        if p.poll() is None:
            p.kill()
            p.wait()


def serve(cli, source, out, *args, scenario=BENCH):
    p = subprocess.Popen([cli, "serve", os.path.join(source, scenario), "--out", str(out), *args],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _servers.append(p)
    line = p.stdout.readline()
    assert " on " in line, line + p.stderr.read()
    return p, line.split(" on ")[1].split(" ")[0]


def test_packets_match_the_worked_examples():
    g = dict(r_cmd=0.30, s_cmd=0, k_r=1, k_s=1, ki_r=0, ki_s=0, ks_r=200, kd_r=30, ks_s=200,
             kd_s=30, k_i=0.08)
    rx = pclink.encode_command(30, g, status=4)
    assert rx.hex().upper() == (
        "7E5B1E00000000000000000000000000000000" "9A99993E000000000000803F0000803F0000000000000000"
        "000048430000F041000048430000F0410AD7A33D" "0400" "8378" "5D7E")
    zero = pclink.encode_command(0, {k: 0 for k in pclink.GAIN_DEFAULTS})
    assert zero[-4:-2] == bytes([0x93, 0x65])
    tx = pclink.encode_telemetry((137, -20), (500, -500), (0, 1000),
                                 (1.5, -1.5, 10, 0, 0.3, 0, 0, 0), 0x3F)
    assert tx[-4:-2] == bytes([0xCD, 0x64])
    assert pclink.crc16_ccitt_false(b"123456789") == 0x29B1
    t = pclink.decode_telemetry(tx)
    assert t.counts == [500, -500] and t.f_r == 10 and t.motor_valid(0) and t.motor_valid(1)
    assert pclink.decode_telemetry(tx[:33] + bytes([tx[33] ^ 1]) + tx[34:]) is None


def test_lockstep_session_over_a_pseudo_terminal(cli, source, tmp_path):
    out = tmp_path / "serve"
    p, path = serve(cli, source, out, "--pty", "--lockstep", "--capture", "--quiet",
                    "--set", "duration_s=3")
    got = []  # (frame index, Telemetry)
    with pclink.Link(path, timeout=5) as link:
        assert isinstance(link._io, serial.Serial)
        link.gains.update(GAINS)
        for k in range(590):
            t = link.read()
            assert t is not None, f"no telemetry packet {k}"
            got.append(t)
            if k == 210:    # after the firmware's first second
                link.write_enable()
            elif k == 212:
                link.bridge_enable()
            elif k == 214:
                link.start(r_cmd=0.30)
            elif k == 330:
                link.start(r_cmd=0.36)
            # Bad packets, after the set-point change has been seen.
            elif k == 450:
                bad = bytearray(pclink.encode_command(30, link.gains, status=4))
                bad[25] ^= 0x40
                link._io.write(bytes(bad))                  # a wrong CRC
            elif k == 455:
                link._io.write(b"\x55" * 69)                # garbage: no 7E 5B in the window
            elif k == 460:
                link._io.write(pclink.encode_command(30, link.gains, status=4)
                               + pclink.encode_command(30, link.gains, status=4))  # too fast
            elif k == 470:
                link._io.write(pclink.encode_command(30, link.gains, status=4)[:40])  # truncated
        # Read what is left until the run ends and the server closes the terminal.
        try:
            while (t := link.read(timeout=2)) is not None:
                got.append(t)
        except serial.SerialException:
            pass
    stdout, stderr = p.communicate(timeout=30)
    assert p.returncode == 0, stderr
    assert "telemetry packets sent" in stdout

    # Every packet read is the run's: the capture's PC-link frames, in order.
    bus = read_csv(out / "bus.csv")
    tel = [(int(t0), bytes.fromhex(b)) for t0, link_, d, b in
           zip(bus["t_start_ns"], bus["link"], bus["dir"], bus["bytes"])
           if link_ == "pc" and d == "tx"]
    # 5 ms to 2.995 s; pyserial's open flushes what waited in the terminal (the first packet).
    assert len(tel) == 599 and len(got) >= 598
    # Every frame at its cycle's start, the one the open flushed included.
    off = [(k, t0) for k, (t0, _) in enumerate(tel) if t0 != 5_000_000 * (k + 1)]
    assert not off, f"telemetry not at the cycle starts (index, t_start_ns): {off[:5]}"
    tel = tel[len(tel) - len(got):]
    for t, (t0, raw) in zip(got, tel):
        c = pclink.decode_telemetry(raw)
        assert (t.log, t.counts, t.velocity_ds1, t.current_dc1, t.status) == \
               (c.log, c.counts, c.velocity_ds1, c.current_dc1, c.status)

    # ... and trajectory.csv's row at the packet's time holds the same cycle's controller output
    # (a packet leaves at a cycle's start with the previous cycle's values).
    traj = read_csv(out / "trajectory.csv")
    row_at = {round(float(t) * 1e9): i for i, t in enumerate(traj["t"])}
    compared = 0
    for t, (t0, _) in zip(got, tel):
        i = row_at[t0]
        if traj["phase"][i] == "-" or t.log == [0.0] * 8:
            continue
        assert t.r == f32(float(traj["r"][i]))
        assert t.f_r == f32(float(traj["f_r"][i]))
        assert t.f_s == f32(float(traj["f_s"][i]))
        assert abs(t.i_cmd_a[0] - float(traj["i_cmd1"][i])) <= 60 / 32768
        assert abs(t.i_cmd_a[1] - float(traj["i_cmd2"][i])) <= 60 / 32768
        compared += 1
    assert compared > 350

    # r follows the commanded set-point: 0.30 m, then 0.36 m (the leg's weight sags it).
    def mean_r(lo, hi):
        v = [t.r for t, (t0, _) in zip(got, tel) if lo <= t0 * 1e-9 < hi]
        return sum(v) / len(v)
    assert abs(mean_r(1.45, 1.65) - 0.30) < 0.01
    assert abs(mean_r(2.00, 2.25) - 0.36) < 0.01

    # The bad packets were counted, and control carried on.
    summary = json.loads((out / "summary.json").read_text())["metrics"]
    assert summary["pc_packets"] >= 5
    assert summary["pc_rejected"] >= 2
    assert summary["pc_bytes_lost"] >= 9
    assert summary["pc_telemetry"] == 599
    assert got[-1].status == 0x3F

    # The session, replayed from its resolved scenario, is the same run byte for byte.
    replay = tmp_path / "replay"
    r = subprocess.run([cli, "run", str(out / "scenario.resolved.yaml"), "--out", str(replay),
                        "--capture"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    for name in ("trajectory.csv", "bus.csv", "summary.json"):
        assert (replay / name).read_bytes() == (out / name).read_bytes(), name


def test_link_logs_the_rows_baleka_log_writes(cli, source, tmp_path):
    """pclink.Link(log=...) and `baleka log` write one format: the same served free swing gives
    the same rows from time 0 on (each drops on open what waited in the terminal, which may
    be a first packet, so one's rows before time 0 may start one later than the other's), and
    an existing file is refused before any packet is read."""
    rows = {}
    for how in ("cli", "python"):
        p, path = serve(cli, source, tmp_path / how, "--lockstep", "--quiet", "--set",
                        "duration_s=1.5", scenario="scenarios/free_swing.yaml")
        f = tmp_path / f"{how}.csv"
        if how == "cli":
            r = subprocess.run([cli, "log", path, "--seconds", "1", "--from-motion", "3",
                                "--out", str(f)], capture_output=True, text=True, timeout=60)
            assert r.returncode == 0, r.stderr
            assert "before it moved, r = 0.4400 m" in r.stdout, r.stdout
        else:
            with pclink.Link(path, timeout=5, log=str(f), from_motion=3) as link:
                while not link.log.moved or link.log.last_time_s + 0.005 < 1.0 - 1e-9:
                    assert link.read() is not None
                assert round(link.log.held[0], 4) == 0.44
        p.send_signal(signal.SIGINT)
        p.communicate(timeout=30)
        text = f.read_text().splitlines()
        assert text[1] == "t,phi1,phi2,dphi1,dphi2,i1,i2,i_cmd1,i_cmd2,f_r,f_s,r,s,valid"
        rows[how] = text[2:]
    before = {k: [r for r in v if r.startswith("-")] for k, v in rows.items()}
    after = {k: [r for r in v if not r.startswith("-")] for k, v in rows.items()}
    assert after["cli"] == after["python"]
    assert len(after["cli"]) == 200 and after["cli"][0].startswith("0,")
    short, full = sorted(before.values(), key=len)
    assert short and short == full[len(full) - len(short):] and len(full) - len(short) <= 1
    # An existing file: refused, the link closed, nothing written.
    listener = socket.socket()
    listener.bind(("127.0.0.1", 0))
    listener.listen(1)
    kept = (tmp_path / "cli.csv").read_text()
    with pytest.raises(RuntimeError, match="exists"):
        pclink.Link(f"tcp:127.0.0.1:{listener.getsockname()[1]}", log=str(tmp_path / "cli.csv"))
    listener.close()
    assert (tmp_path / "cli.csv").read_text() == kept


def test_a_log_of_a_swing_reads_the_drives_velocity_gain(cli, source, tmp_path):
    """docs/calibration.md's check on the rig: the change of phi from packet to packet, per 5 ms,
    against the drives' reported rates (a line through zero; the counts are the noisy side) has
    the slope 1 / drive.velocity_gain. A swing served at gains 1 and 2, logged by `baleka log`."""
    for gain in (1.0, 2.0):
        p, path = serve(cli, source, tmp_path / f"g{gain}", "--lockstep", "--quiet",
                        "--set", "duration_s=3.5", "--set", "initial.theta_rad=0.5",
                        "--set", "model.motor_friction_nm=0.002",
                        "--set", f"drive.velocity_gain={gain}", scenario="scenarios/free_swing.yaml")
        f = tmp_path / f"g{gain}.csv"
        r = subprocess.run([cli, "log", path, "--seconds", "3", "--out", str(f)],
                           capture_output=True, text=True, timeout=60)
        assert r.returncode == 0, r.stderr
        p.send_signal(signal.SIGINT)
        p.communicate(timeout=30)
        log = read_csv(f)
        t = [as_float(x) for x in log["t"]]
        for m in ("1", "2"):
            phi = [as_float(x) for x in log["phi" + m]]
            rate = [as_float(x) for x in log["dphi" + m]]
            vv = dv = 0.0
            for k in range(len(t) - 1):
                d = (phi[k + 1] - phi[k]) / (t[k + 1] - t[k])
                v = 0.5 * (rate[k] + rate[k + 1])
                vv, dv = vv + v * v, dv + v * d
            assert vv / dv == pytest.approx(gain, rel=0.01), (gain, m)


def _relay(upstream, corrupt, drop):
    """A TCP relay from `upstream` (tcp:HOST:PORT) that flips a bit in the bytes numbered in
    `corrupt` and leaves out those in `drop`: a noisy link. Returns its own tcp:... address."""
    host, _, port = upstream[4:].rpartition(":")
    listener = socket.socket()
    listener.bind(("127.0.0.1", 0))
    listener.listen(1)

    def run():
        client, _ = listener.accept()
        listener.close()
        with socket.create_connection((host, int(port))) as robot, client:
            n = 0
            while True:
                chunk = robot.recv(4096)
                if not chunk:
                    return
                out = bytearray()
                for b in chunk:
                    if n in corrupt:
                        b ^= 0x10
                    if n not in drop:
                        out.append(b)
                    n += 1
                try:
                    client.sendall(bytes(out))
                except OSError:
                    return

    threading.Thread(target=run, daemon=True).start()
    return f"tcp:127.0.0.1:{listener.getsockname()[1]}"


def test_a_log_through_a_noisy_link_keeps_the_lost_packets_time(cli, source, tmp_path):
    """Packets lost on the link (three with a flipped bit, two of them back to back, and one
    short of a byte) have no rows in `baleka log`'s file, and every other row is the clean
    link's row of the same served swing, at the same time: the lost packets' 5 ms stay in t.
    pclink.Link(log=...) through the same noisy link writes the same rows."""
    size = pclink.TELEMETRY_BYTES
    lost_at = [150, 151, 230, 300]  # packets 0.75-1.5 s into the stream
    corrupt = {k * size + 30 for k in lost_at[:3]}
    drop = {lost_at[3] * size + 10}
    rows, stdout = {}, {}
    for how in ("clean", "noisy", "python"):
        p, where = serve(cli, source, tmp_path / how, "--tcp", "0", "--lockstep", "--quiet",
                         "--set", "duration_s=2.5", scenario="scenarios/free_swing.yaml")
        port = where if how == "clean" else _relay(where, corrupt, drop)
        f = tmp_path / f"{how}.csv"
        if how == "python":
            with pclink.Link(port, timeout=5, log=str(f), from_motion=3) as link:
                while not link.log.moved or link.log.last_time_s + 0.005 < 2.0 - 1e-9:
                    assert link.read() is not None
                assert link.log.lost == 4 and link.parser.packets_lost == 4
        else:
            r = subprocess.run([cli, "log", port, "--seconds", "2", "--from-motion", "3",
                                "--out", str(f)], capture_output=True, text=True, timeout=60)
            assert r.returncode == 0, r.stderr
            stdout[how] = r.stdout
        p.send_signal(signal.SIGINT)
        p.communicate(timeout=30)
        rows[how] = f.read_text().splitlines()[2:]
    assert "0 lost on the link" in stdout["clean"], stdout["clean"]
    assert "4 lost on the link" in stdout["noisy"], stdout["noisy"]
    assert rows["python"] == rows["noisy"]
    clean = set(rows["clean"])
    assert all(row in clean for row in rows["noisy"])
    missing = [row for row in rows["clean"] if row not in set(rows["noisy"])]
    assert len(missing) == 4
    # Consecutive slots for the two in a row; the clean rows' last time is the noisy one's.
    t = [round(float(row.split(",")[0]) / 0.005) for row in missing]
    assert t[1] == t[0] + 1 and t[3] - t[0] == lost_at[3] - lost_at[0], t
    assert rows["noisy"][-1] == rows["clean"][-1]


def test_tcp_and_ctrl_c_write_the_results(cli, source, tmp_path):
    out = tmp_path / "tcp"
    ready = tmp_path / "ready"
    p, where = serve(cli, source, out, "--tcp", "0", "--lockstep", "--quiet",
                     "--ready-file", str(ready))
    # The ready file holds what the clients take: pclink.Link opens it as it is.
    assert where.startswith("tcp:127.0.0.1:")
    assert ready.read_text().strip() == where
    with pclink.Link(ready.read_text().strip(), timeout=5) as link:
        frames = [link.read() for _ in range(50)]
        assert all(f is not None and f.status == 0x3F for f in frames[1:])
        p.send_signal(signal.SIGINT)
        stdout, stderr = p.communicate(timeout=30)
    assert p.returncode == 130, stderr  # interrupted, with its results complete up to then
    assert "(stopped)" in stdout
    assert (out / "trajectory.csv").exists() and not (tmp_path / "tcp.partial").exists()
    resolved = (out / "scenario.resolved.yaml").read_text()
    stopped = [ln for ln in resolved.splitlines() if ln.startswith("duration_s:")]
    assert stopped and 0.2 < float(stopped[0].split(":")[1]) < 60


def test_real_time_paces_the_telemetry_to_the_wall_clock(cli, source, tmp_path):
    p, path = serve(cli, source, tmp_path / "rt", "--pty", "--quiet", "--set", "duration_s=2")
    with pclink.Link(path, timeout=5) as link:
        assert link.read() is not None
        link._io.reset_input_buffer()  # what waited in the terminal before the client came
        link._parser = pclink.TelemetryParser()
        t0 = time.monotonic()
        n = 0
        while time.monotonic() - t0 < 1.0:
            if link.read(timeout=1) is not None:
                n += 1
    p.wait(timeout=30)
    assert p.returncode == 0
    # 200 packets per second of wall time (loosely: the machine may be busy).
    assert 120 <= n <= 205, n


def test_a_log_that_joins_a_running_robot_starts_with_its_live_packets(cli, source, tmp_path):
    """A log opened on a robot already sending starts with what the robot sends then: the
    bytes that waited in the port (here serve's terminal, full after 2 s nobody read, its
    later packets lost whole) are dropped on open, so every row is the served swing at one
    offset: the leg angle from the log's motor angles is the run's own within an encoder
    count, and no packet is lost."""
    p, path = serve(cli, source, tmp_path / "rt", "--pty", "--quiet", "--set", "duration_s=6",
                    scenario="scenarios/free_swing.yaml")
    time.sleep(2.0)
    f = tmp_path / "late.csv"
    # Longer than the terminal holds (about 1.6 s of packets), so the log reaches past it.
    r = subprocess.run([cli, "log", path, "--seconds", "2.5", "--out", str(f)],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert "0 lost on the link" in r.stdout, r.stdout
    p.communicate(timeout=60)
    assert p.returncode == 0
    log = read_csv(f)
    run = read_csv(tmp_path / "rt" / "trajectory.csv")
    truth = [math.atan2(float(x), -float(z)) for x, z in zip(run["foot_x"], run["foot_z"])]
    seen = [kinematics.forward(float(a), float(b))[1] for a, b in zip(log["phi1"], log["phi2"])]
    assert max(seen) - min(seen) > 0.1  # the leg swings through the log
    best = min(max(abs(a - b) for a, b in zip(seen, truth[k:]))
               for k in range(len(truth) - len(seen)))
    assert best < 2 * math.pi / 2000, best


def test_a_serve_no_client_read_ends_with_its_run(cli, source, tmp_path):
    """`serve` gives a client up to 2 s after the run to take its last packets; with none
    (no TCP client, a terminal nobody read, a terminal a client read and closed) it ends with
    the run: 1 s of run at ten times real time is 0.1 s, and its wall time (set-up included)
    stays well short of the 2 s."""
    for how in ("--pty", "--tcp", "--pty closed"):
        args = [how.split()[0]] + (["0"] if how == "--tcp" else [])
        p, path = serve(cli, source, tmp_path / how[2:].replace(" ", "_"), *args, "--speed", "10",
                        "--set", "duration_s=1", scenario="scenarios/free_swing.yaml")
        if how == "--pty closed":
            with serial.Serial(path, timeout=2) as port:
                assert port.read(1)  # a client that read, then went away before the end
        stdout, stderr = p.communicate(timeout=60)
        assert p.returncode == 0, stderr
        m = re.search(r"1\.000 s of run in ([0-9.]+) s", stdout)
        assert m and float(m.group(1)) < 1.5, stdout


def test_lockstep_survives_a_client_that_flushes_instead_of_reading(cli, source, tmp_path):
    # pyserial flushes the terminal on open: a packet waiting there was never read.
    p, path = serve(cli, source, tmp_path / "flush", "--lockstep", "--quiet",
                    "--set", "duration_s=0.5")
    with pclink.Link(path, timeout=5) as link:
        time.sleep(0.2)  # the first packet is in the terminal by now
        link._io.reset_input_buffer()
        got = [link.read(timeout=3) for _ in range(20)]
        assert all(t is not None for t in got)
    p.send_signal(signal.SIGINT)
    p.communicate(timeout=30)
    assert p.returncode == 130


def test_serve_refuses_bad_options(cli, source, tmp_path):
    r = subprocess.run([cli, "serve", os.path.join(source, BENCH), "--pty", "--tcp", "1"],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "not both" in r.stderr
    r = subprocess.run([cli, "serve", os.path.join(source, BENCH), "--set", "bus.ideal=true",
                        "--out", str(tmp_path / "x")], capture_output=True, text=True)
    assert r.returncode == 2 and "pc_link.mode" in r.stderr


def test_the_documented_sessions_run(cli, source, tmp_path):
    text = open(os.path.join(source, "docs", "pc_link.md")).read()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert len(blocks) == 2
    finals = []
    for k, block in enumerate(blocks):
        p, path = serve(cli, source, tmp_path / f"readme{k}", "--lockstep", "--quiet")
        scope = {"PORT": path}
        exec(block, scope)
        p.send_signal(signal.SIGINT)
        p.communicate(timeout=30)
        assert p.returncode == 130
        finals.append(scope)
    assert abs(finals[0]["log"][-1][0] - 0.36) < 0.01
    assert abs(finals[1]["t"].r - 0.32) < 0.01
