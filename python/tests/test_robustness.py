"""Careless calls (issue 10): an out= that overlaps an input, one out= shared
by several threads, bools for numbers, Ctrl-C during a long call. No panic
may reach Python (pyo3's PanicException is a BaseException, which
``except Exception`` misses): each call works or raises an Exception that
names the argument."""

from __future__ import annotations

import os
import signal
import sys
import threading
import time
from typing import Any, Callable, Dict, List

import numpy as np
import pytest
import texspace

P = np.array([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
C = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
IX = np.array([[0, 1, 2], [0, 1, 3]], dtype=np.uint32)


def inside(buf: np.ndarray, offset: int, shape: tuple[int, ...]) -> np.ndarray:
    n = int(np.prod(shape))
    return buf[offset : offset + n].reshape(shape)


# ------------------------------------------------------------- overlap


@pytest.mark.parametrize("victim", ["positions", "uvs"])
@pytest.mark.parametrize("call", ["frames", "mesh_lights", "point_matrices"])
def test_out_overlapping_an_input_is_refused(victim: str, call: str) -> None:
    buf = np.zeros(64)
    p = inside(buf, 0, (4, 3))
    c = inside(buf, 12, (4, 2))
    p[:] = P
    c[:] = C
    start = 0 if victim == "positions" else 12
    shape = {"frames": (2, 3, 3), "mesh_lights": (2, 1, 3), "point_matrices": (2, 4, 4)}[call]
    out = inside(buf, start + 2, shape)  # overlaps, does not start at the same address
    run: Dict[str, Callable[[], Any]] = {
        "frames": lambda: texspace.frames(p, c, IX, out=out),
        "mesh_lights": lambda: texspace.mesh_lights(p, c, IX, directions=[[0, 0, 1]], out=out),
        "point_matrices": lambda: texspace.point_matrices(p, c, IX, out=out),
    }
    before = buf.copy()
    with pytest.raises(ValueError, match=f"out overlaps {victim}"):
        run[call]()
    np.testing.assert_array_equal(buf, before)  # nothing written


def test_out_overlapping_lights_or_frames_is_refused() -> None:
    buf = np.zeros(64)
    d = inside(buf, 0, (1, 3))
    d[:] = [0, 0, 1]
    with pytest.raises(ValueError, match="out overlaps directions"):
        texspace.mesh_lights(P, C, IX, directions=d, out=inside(buf, 0, (2, 1, 3)))
    with pytest.raises(ValueError, match="out overlaps points"):
        texspace.mesh_lights(P, C, IX, points=d, out=inside(buf, 0, (2, 1, 3)))
    m = texspace.frames(P, C, IX)
    mb = np.zeros(64)
    f = inside(mb, 0, (2, 3, 3))
    f[:] = m
    with pytest.raises(ValueError, match="out overlaps frames"):
        texspace.lights(f, [[0, 0, 1]], out=inside(mb, 9, (2, 1, 3)))


def test_disjoint_views_of_one_buffer_work() -> None:
    buf = np.zeros(64)
    p = inside(buf, 0, (4, 3))
    c = inside(buf, 12, (4, 2))
    p[:] = P
    c[:] = C
    out = inside(buf, 20, (2, 3, 3))
    assert texspace.frames(p, c, IX, out=out) is out
    np.testing.assert_array_equal(out, texspace.frames(P, C, IX))


# ------------------------------------------------------------- threads


def test_one_out_shared_by_threads_works_or_raises_value_error() -> None:
    """Two threads fill the same out= at once. Whichever borrows it first
    computes; the other must get ValueError naming out= (never a
    PanicException). Repeated, so that the calls overlap in time."""
    rng = np.random.default_rng(1)
    t = 400_000
    p = rng.normal(size=(3 * t, 3))
    c = rng.normal(size=(3 * t, 2))
    out = np.empty((t, 3, 3))
    outcomes: List[str] = []
    lock = threading.Lock()

    def worker(barrier: threading.Barrier) -> None:
        barrier.wait()
        try:
            texspace.frames(p, c, out=out, threads=1)
            r = "ok"
        except ValueError as e:
            r = "value-error" if "out is in use by another texspace call" in str(e) else f"other: {e!r}"
        except BaseException as e:  # noqa: BLE001 - a PanicException is what this test catches
            r = f"base: {type(e).__module__}.{type(e).__name__}: {e}"
        with lock:
            outcomes.append(r)

    for _ in range(4):
        barrier = threading.Barrier(2)
        ts = [threading.Thread(target=worker, args=(barrier,)) for _ in range(2)]
        for th in ts:
            th.start()
        for th in ts:
            th.join()
        if "value-error" in outcomes:
            break
    bad = [o for o in outcomes if o not in ("ok", "value-error")]
    assert not bad, bad
    assert "ok" in outcomes
    # The result of the successful calls is right.
    np.testing.assert_array_equal(out, texspace.frames(p, c, threads=1))


def test_input_being_written_by_another_thread() -> None:
    """An array that one call is writing (its out=) given to another call as
    an input: that call works (after) or raises ValueError naming it."""
    rng = np.random.default_rng(2)
    t = 400_000
    p = rng.normal(size=(3 * t, 3))
    c = rng.normal(size=(3 * t, 2))
    out = np.empty((t, 3, 3))
    frames_in = out  # transform_lights reads frames while frames() writes them
    outcomes: List[str] = []

    def writer() -> None:
        try:
            texspace.frames(p, c, out=out, threads=1)
            outcomes.append("writer ok")
        except ValueError as e:  # the reader borrowed it first
            outcomes.append("writer value-error" if "out is in use by another texspace call" in str(e) else f"writer: {e!r}")
        except BaseException as e:  # noqa: BLE001 - a PanicException is what this test catches
            outcomes.append(f"writer base: {type(e).__name__}: {e}")

    w = threading.Thread(target=writer)
    w.start()
    while w.is_alive():
        try:
            texspace.lights(frames_in[:1], [[0, 0, 1]])
            outcomes.append("ok")
        except ValueError as e:
            assert "frames is being written by another texspace call" in str(e) or "not finite" in str(e), e
            outcomes.append("value-error")
        except BaseException as e:  # noqa: BLE001
            w.join()
            pytest.fail(f"{type(e).__name__}: {e}")
    w.join()
    bad = [o for o in outcomes if o not in ("ok", "value-error", "writer ok", "writer value-error")]
    assert not bad, bad
    assert any(o.startswith("writer") for o in outcomes)


# ------------------------------------------------------------- bools


BOOLS = [True, False, np.True_]


@pytest.mark.parametrize("b", BOOLS, ids=["True", "False", "np.True_"])
def test_bools_are_not_numbers(b: Any) -> None:
    calls: List[Callable[[], Any]] = [
        lambda: texspace.frames(P, C, IX, depth=b),
        lambda: texspace.mesh_lights(P, C, IX, directions=[[0, 0, 1]], depth=b),
        lambda: texspace.point_matrices(P, C, IX, depth=b),
        lambda: texspace.vertex_frames(P, C, IX, depth=b),
    ]
    for f in calls:
        with pytest.raises(TypeError, match="depth must be a positive number, got (bool|bool_)"):
            f()
    with pytest.raises(TypeError, match="tol must be a finite number >= 0, got (bool|bool_)"):
        texspace.analyze(P, C, IX, tol=b)
    with pytest.raises(TypeError, match="threads must be an int or None"):
        texspace.frames(P, C, IX, threads=b)
    with pytest.raises(TypeError, match="rule must be a rule name"):
        texspace.frames(P, C, IX, rule=b)


def test_native_module_refuses_bools_too() -> None:
    """The private native functions check on their own (they are reachable)."""
    from texspace import _texspace as native

    out = np.empty((2, 3, 3))
    st = np.empty(2, np.uint8)
    with pytest.raises(TypeError, match="depth must be a positive number, got bool"):
        native.frames(P, C, IX, out, st, "estimate", True, "direction", None)
    with pytest.raises(TypeError, match="threads must be an int or None, got bool"):
        native.frames(P, C, IX, out, st, "estimate", 1.0, "direction", True)
    with pytest.raises(TypeError, match="tol must be a finite number >= 0, got bool"):
        native.analyze(P, C, IX, True, None)
    with pytest.raises(ValueError, match="out overlaps positions"):
        native.frames(P, C, IX, P.reshape(-1)[:9].reshape(1, 3, 3), st, "estimate", 1.0, "direction", None)


# ------------------------------------------------------------- Ctrl-C


@pytest.mark.skipif(sys.platform == "win32", reason="SIGINT from a thread is POSIX")
@pytest.mark.skipif(threading.current_thread() is not threading.main_thread(), reason="signals reach the main thread only")
def test_ctrl_c_interrupts_a_long_call() -> None:
    """SIGINT sent by a timer thread a quarter into a 20M-triangle
    single-thread call (a fifth into it) raises KeyboardInterrupt within
    0.2 s or a fifth of the call's own uninterrupted duration, whichever is
    larger (the chunks are about 2.6 % of it, so this leaves room for a
    loaded machine; before the fix it arrived only when the call ended,
    four fifths later)."""
    t = 20_000_000
    n = 1001
    xs, ys = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n))
    p = np.stack([xs.ravel(), ys.ravel(), np.zeros(n * n)], 1).astype(np.float32)
    c = p[:, :2] * np.float32(2.0)
    quad = np.arange(n * (n - 1)).reshape(n - 1, n)[:, :-1].ravel().astype(np.uint32)
    tri = np.concatenate([np.stack([quad, quad + 1, quad + n + 1], 1), np.stack([quad, quad + n + 1, quad + n], 1)])
    ix = np.resize(tri, (t, 3))
    out = np.empty((t, 3, 3), np.float32)

    texspace.frames(p, c, ix, out=out, threads=1)  # touch every page of out once
    start = time.perf_counter()
    texspace.frames(p, c, ix, out=out, threads=1)
    duration = time.perf_counter() - start

    delay = duration / 5
    # A shell starts a background job (`cmd &`) with SIGINT ignored, and
    # Python then installs no KeyboardInterrupt handler: install its own for
    # the test, whatever started it.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        for _attempt in range(8):
            sent: List[float] = []
            state: Dict[str, float] = {}

            def interrupt() -> None:
                sent.append(time.perf_counter())
                os.kill(os.getpid(), signal.SIGINT)

            timer = threading.Timer(delay, interrupt)
            try:
                timer.start()
                texspace.frames(p, c, ix, out=out, threads=1)
                state["finished"] = time.perf_counter()
                time.sleep(2 * duration + 1)  # a late interrupt lands here
            except KeyboardInterrupt:
                state["caught"] = time.perf_counter()
            finally:
                timer.cancel()
                timer.join()
            assert sent, "the timer never fired"
            allowed = max(0.2, duration / 5)
            if "finished" in state and state["finished"] - sent[0] < allowed:
                # The call ended before the timer fired, or within the allowed
                # latency after it (a faster run than the timed one: the signal
                # landed in its last chunks): inconclusive, try earlier.
                delay /= 2
                continue
            assert "finished" not in state, (
                f"SIGINT during the call was ignored: the call ran on {state['finished'] - sent[0]:.3f} s after it, to its end"
                f" (allowed {allowed:.3f} s; the call takes {duration:.3f} s)"
            )
            latency = state["caught"] - sent[0]
            print(f"uninterrupted call {duration:.3f} s; KeyboardInterrupt {latency * 1000:.1f} ms after SIGINT")
            assert latency < allowed, f"KeyboardInterrupt {latency:.3f} s after SIGINT (the call takes {duration:.3f} s)"
            return
        pytest.fail("every call ended before the timer fired")
    finally:
        signal.signal(signal.SIGINT, previous)
