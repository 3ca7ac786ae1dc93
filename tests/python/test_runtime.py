"""What a Python user expects of long calls: Ctrl-C stops them, other
threads run meanwhile, and forked worker processes can simulate."""

import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

import ballpass

LONG = {"simulation.settle_s": 0.0, "simulation.duration_s": 30.0}


def test_ctrl_c_interrupts_a_long_simulation_promptly():
    child = textwrap.dedent(
        f"""
        import sys, time, ballpass
        print("started", flush=True)
        t0 = time.monotonic()
        try:
            ballpass.simulate(set={LONG!r}, backend="cpu")
        except KeyboardInterrupt:
            print("interrupted", time.monotonic() - t0, flush=True)
            sys.exit(0)
        print("finished", flush=True)
        sys.exit(1)
        """
    )
    p = subprocess.Popen([sys.executable, "-c", child], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert p.stdout.readline().strip() == "started"
        time.sleep(1.5)  # well inside the 30 simulated seconds (minutes of work)
        sent = time.monotonic()
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=20)
        took = time.monotonic() - sent
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == 0, f"{out}\n{err}"
    assert out.startswith("interrupted"), out
    assert took < 2.0, f"the interrupt took {took:.2f} s"


def test_a_long_call_releases_the_gil():
    ticks = 0
    done = threading.Event()

    def run():
        ballpass.simulate(set={"simulation.settle_s": 0.0, "simulation.duration_s": 0.05}, backend="cpu")
        done.set()

    t = threading.Thread(target=run)
    t.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    t.join()
    # With the GIL held through the run this thread would not tick at all.
    assert ticks > 20


def test_a_forked_worker_simulates_after_its_parent_did():
    if not hasattr(os, "fork"):
        pytest.skip("no fork on this platform")
    s = {"simulation.settle_s": 0.0, "simulation.duration_s": 0.01}
    a = ballpass.simulate(set=s, backend="cpu")
    ballpass.ensemble(variants=2, vary={"operating.shaft_rpm": (6000, 9000)}, set=s, backend="cpu")
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:
        # The child: the parent's thread pool did not survive the fork.
        try:
            b = ballpass.ensemble(variants=2, vary={"operating.shaft_rpm": (6000, 9000)}, set=s, backend="cpu")
            c = ballpass.simulate(set=s, backend="cpu")
            ok = np.array_equal(c.signals["housing_acceleration_y"], a.signals["housing_acceleration_y"]) and len(b) == 2
            os.write(w, b"ok" if ok else b"differs")
        finally:
            os._exit(0)
    os.close(w)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        done, _ = os.waitpid(pid, os.WNOHANG)
        if done:
            break
        time.sleep(0.05)
    else:
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
        pytest.fail("the forked child hung")
    assert os.read(r, 16) == b"ok"
