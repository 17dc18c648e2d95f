"""Ctrl-C during a run (issue #9 item 3), each in a child process: SIGINT sent while the
core integrates raises a plain KeyboardInterrupt out of ``maglev.simulate`` (never a
``pyo3_runtime.PanicException``), also when the run is the process's first use of the core,
and the ``maglev`` command exits with 130. The latency from the signal to the exception is
printed (run with ``-s`` to see it), not asserted."""

from __future__ import annotations

import os
import select
import signal
import subprocess
import sys
import time

import pytest
from maglev.scenarios import liftoff_model

#: The child: runs the lift-off model (read from the spec file argv[1]) for hours (RK4:
#: 2.5e5 s at 0.25 ms, 1e9 steps; DOPRI5: 1e7 s), so that only an interrupt ends it within
#: the test's 60 s guard; prints "started" just before the run and, on KeyboardInterrupt,
#: the exception's class, the monotonic time it arrived (CLOCK_MONOTONIC: the parent's
#: clock too) and the function it was raised in (simulate, around the core's run: not
#: Python code after the run returned), then runs again briefly to show the core still
#: works.
CHILD = r"""
import signal, sys, time
# Python installs this handler itself unless SIGINT was ignored by whoever started us (a
# background job of a non-interactive shell): install it so that the test means the same.
signal.signal(signal.SIGINT, signal.default_int_handler)
import maglev

spec, method, warm = sys.argv[1], sys.argv[2], sys.argv[3] == "warm"
model = maglev.Model.from_json(open(spec).read())
if warm:
    maglev.simulate(model, t_end=0.01, dt=2.5e-4)
long = dict(t_end=2.5e5, dt=2.5e-4) if method == "rk4" else dict(t_end=1.0e7)
print("started", flush=True)
try:
    maglev.simulate(model, method=method, output_rate=0.01, max_steps=10**10, **long)
except KeyboardInterrupt as exc:
    now = time.monotonic()
    kind = type(exc)
    tb = exc.__traceback__
    while tb.tb_next is not None:
        tb = tb.tb_next
    where = f"{tb.tb_frame.f_code.co_filename.rsplit('/', 1)[-1]}:{tb.tb_frame.f_code.co_name}"
    print("caught", f"{kind.__module__}.{kind.__qualname__}", repr(now), where, flush=True)
    again = maglev.simulate(model, t_end=0.01, dt=2.5e-4)
    print("again", again.status.kind, flush=True)
    sys.exit(0)
print("finished", flush=True)
sys.exit(1)
"""


@pytest.fixture(scope="module")
def spec(tmp_path_factory):
    """The default lift-off model's JSON description, in a file."""
    path = tmp_path_factory.mktemp("interrupt") / "liftoff.json"
    path.write_text(liftoff_model()[0].spec)
    return path


def _start(args: list[str]) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def _wait_for(child: subprocess.Popen, line: str, timeout: float = 60.0) -> None:
    """Waits until the child prints ``line`` (fails if it exits or stays silent)."""
    ready, _, _ = select.select([child.stdout], [], [], timeout)
    if not ready:
        child.kill()
        pytest.fail(f"the child printed nothing within {timeout} s")
    got = child.stdout.readline().strip()
    if got != line:
        child.kill()
        _, err = child.communicate()
        pytest.fail(f"the child printed {got!r} instead of {line!r}; stderr:\n{err}")


def _interrupt(child: subprocess.Popen, delay: float = 0.5) -> tuple[float, str, str]:
    """Sends SIGINT ``delay`` [s] after the run started; the monotonic send time and the
    output."""
    time.sleep(delay)
    sent = time.monotonic()
    os.kill(child.pid, signal.SIGINT)
    try:
        out, err = child.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        child.kill()
        out, err = child.communicate()
        pytest.fail(f"the child did not stop within 60 s of SIGINT; stdout:\n{out}\n{err}")
    return sent, out, err


@pytest.mark.parametrize(
    ("method", "warm"),
    [("rk4", "warm"), ("rk4", "fresh"), ("dopri5", "fresh")],
    ids=["rk4_after_a_run", "rk4_first_use", "dopri5_first_use"],
)
def test_ctrl_c_raises_a_plain_keyboard_interrupt(spec, method, warm):
    child = _start(["-c", CHILD, str(spec), method, warm])
    _wait_for(child, "started")
    sent, out, err = _interrupt(child)
    assert "PanicException" not in err and "Traceback" not in err, err
    assert child.returncode == 0, (out, err)
    lines = out.splitlines()
    assert "finished" not in lines  # the run did not go on to its end
    caught = lines[0].split()
    assert caught[:2] == ["caught", "builtins.KeyboardInterrupt"], out
    assert caught[3] == "simulation.py:simulate", out  # raised by the core's run
    assert lines[1] == "again completed"  # the core runs again after an interrupt
    latency = float(caught[2]) - sent
    print(f"\nCtrl-C latency ({method}, {warm}): {latency * 1e3:.2f} ms")


def test_ctrl_c_stops_the_command_line_with_exit_code_130():
    code = (
        "import signal, sys\n"
        "signal.signal(signal.SIGINT, signal.default_int_handler)  # as in CHILD\n"
        "import maglev.cli, maglev.scenarios\n"
        "print('started', flush=True)\n"
        "sys.exit(maglev.cli.main(['liftoff', '--t-end', '1e4', '--output-rate', '1']))\n"
    )
    child = _start(["-c", code])
    _wait_for(child, "started")
    _, out, err = _interrupt(child)
    assert child.returncode == 130, (out, err)
    assert err == "maglev liftoff: interrupted\n"
    assert out == ""  # no summary of a run that was cut short
