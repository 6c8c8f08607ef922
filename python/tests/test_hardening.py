"""The Python binding under careless use (issue 37, item 8): ``out`` that is
the input, panics, Ctrl-C during a long call, arrays that are not real
coordinates, counts out of range, a truth of the wrong size."""

import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import meshfilter

V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
F = np.array([[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]])


@pytest.mark.parametrize("call", [
    lambda v, out: meshfilter.smooth(v, F, out=out),
    lambda v, out: meshfilter.denoise(v, F, preset="organic", out=out),
    lambda v, out: meshfilter.integrate(v, F, meshfilter.normals(v, F), out=out),
])
def test_out_may_be_the_input(call):
    expected = call(V.copy(), None)
    v = V.copy()
    got = call(v, v)
    assert got is v
    assert np.array_equal(v, expected)
    w = V.copy()
    call(w, w[:])
    assert np.array_equal(w, expected)


@pytest.mark.parametrize("bad", [
    V.astype(complex),
    V.astype(bool),
    V.astype(object),
    V.astype(str),
])
def test_only_real_numbers_are_coordinates(bad):
    with pytest.raises(ValueError, match="vertices must be a real floating array"):
        meshfilter.smooth(bad, F)


def test_integer_and_float32_coordinates_are_converted():
    assert np.array_equal(meshfilter.smooth(V.astype(np.float32), F), meshfilter.smooth(V, F))
    assert np.array_equal(meshfilter.smooth(V.astype(np.int64), F), meshfilter.smooth(V, F))


def test_counts_out_of_range_are_value_errors_naming_the_argument():
    with pytest.raises(ValueError, match="steps"):
        meshfilter.smooth(V, F, steps=-1)
    with pytest.raises(ValueError, match="rounds"):
        meshfilter.denoise(V, F, rounds=-3)
    with pytest.raises(ValueError, match="steps"):
        meshfilter.smooth(V, F, steps=2**70)


def test_compare_names_a_truth_of_the_wrong_size():
    with pytest.raises(ValueError, match="truth has 5 vertices"):
        meshfilter.compare(V, F, np.zeros((5, 3)))


def test_no_panic_escapes_as_a_base_exception():
    guarded = meshfilter._Guarded(type("M", (), {"f": staticmethod(lambda: (_ for _ in ()).throw(_panic()))}))
    with pytest.raises(RuntimeError, match="internal error"):
        guarded.f()


def _panic():
    # pyo3's PanicException is a BaseException subclass of that name.
    return type("PanicException", (BaseException,), {})("AlreadyBorrowed")


# The long call, in a process of its own: a real SIGINT as a terminal's
# Ctrl-C sends it, to an interpreter whose signal handling no other test has
# touched (threads, event loops and handlers left by Dask or the browser
# tests stay in the test process). The child installs Python's own SIGINT
# handler, as an interactive interpreter has it: a shell that runs the test
# command in the background (`cmd &` without job control, as scripts and
# CI runners do) starts it with SIGINT ignored, every process inherits
# that, and Python then keeps it ignored, so the interrupt never arrived
# (the test hung in such runs, whichever profile built the module).
CTRL_C_CHILD = r"""
import faulthandler, signal, sys
signal.signal(signal.SIGINT, signal.default_int_handler)
import meshfilter
faulthandler.register(signal.SIGUSR1)
v, f = meshfilter.read(sys.argv[1])
print("ready", flush=True)
try:
    meshfilter.smooth(v, f, steps=100_000, weights="cotan", nonlinear=True)
except KeyboardInterrupt:
    print("interrupted", flush=True)
    sys.exit(0)
print("ran to the end", flush=True)
sys.exit(1)
"""


def test_ctrl_c_interrupts_a_long_call_within_a_second():
    child = subprocess.Popen(
        [sys.executable, "-c", CTRL_C_CHILD, str(meshfilter_sample())],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline().strip() == "ready"
        time.sleep(0.5)  # well inside the 100,000 steps
        sent = time.perf_counter()
        child.send_signal(signal.SIGINT)
        try:
            out, err = child.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            # A lost interrupt fails the test in 10 s instead of running
            # the 100,000 steps for minutes, with where the child was.
            pytest.fail("no exit 10 s after SIGINT; the child's stacks:\n"
                        + stacks_of(child))
        elapsed = time.perf_counter() - sent
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
    assert child.returncode == 0 and out.strip() == "interrupted", (out, err)
    assert elapsed < 1.5, elapsed


def stacks_of(child):
    """The Python stacks (faulthandler, on SIGUSR1) and, when gdb is there,
    the native stacks of a process that is still running."""
    native = ""
    if shutil.which("gdb"):
        native = subprocess.run(
            ["gdb", "-p", str(child.pid), "-batch", "-ex", "thread apply all bt"],
            capture_output=True, text=True, timeout=60).stdout
    child.send_signal(signal.SIGUSR1)
    time.sleep(0.5)
    child.kill()
    _, err = child.communicate()
    return f"{err}\n{native}"


def meshfilter_sample():
    from conftest import MESHES
    return MESHES / "models" / "stanford-bunny.obj"
