"""The hostile-value sweep of the Python API (issue 33; the tables and the rules are in
hostile_sweep.py): one test per public function, method, constructor and settings class,
each running its cases in a pool of worker processes, so that a crash or a hang is reported
with the case that caused it. `pytest -m sweep` runs the sweep alone; it is part of the
normal run too."""
import json
import math
import os
import select
import subprocess
import sys
import threading
import time
import queue

import pytest

import hostile_sweep as hs

pytestmark = pytest.mark.sweep

WORKERS = 2
TARGETS = hs.surface()
CASES = hs.cases(TARGETS)


class Pool:
    """Worker processes (hostile_sweep.py --worker), each taking case indices on stdin and
    answering on a pipe; one that dies or runs a case past the timeout is reported for that
    case and replaced."""

    def __init__(self, root, n, command=None, timeout=hs.TIMEOUT_S):
        self.root, self.timeout = root, timeout
        self.command = command or [sys.executable, hs.__file__, "--worker", root]
        self.seconds = {}
        self.lock = threading.Lock()
        self.procs = [None] * n

    def _start(self):
        r, w = os.pipe()
        p = subprocess.Popen(self.command + [str(w)],
                             stdin=subprocess.PIPE, stdout=subprocess.DEVNULL,
                             stderr=subprocess.PIPE, pass_fds=(w,), text=True,
                             cwd=self.root)
        os.close(w)
        return p, os.fdopen(r, "r")

    def _stop(self, slot):
        p, r = self.procs[slot]
        p.kill()
        p.wait()
        r.close()
        self.procs[slot] = None

    def _run(self, slot, k):
        """The failure text of case k on worker `slot` (None: handled well)."""
        if self.procs[slot] is None:
            self.procs[slot] = self._start()
        p, r = self.procs[slot]
        p.stdin.write("%d\n" % k)
        p.stdin.flush()
        ready, _, _ = select.select([r], [], [], self.timeout)
        line = r.readline() if ready else ""
        if line:
            answer = json.loads(line)
            with self.lock:
                self.seconds[CASES[k]] = answer["seconds"]
            return answer["failure"]
        case = "%s(%s=<%s>)" % CASES[k] if CASES[k][1] else "%s (baseline)" % CASES[k][0]
        if not ready:
            self._stop(slot)
            return "%s: hang (no answer in %d s)" % (case, self.timeout)
        p.wait()
        err = p.stderr.read()[-500:]
        self._stop(slot)
        return "%s: the worker died (exit %d): %s" % (case, p.returncode, err.strip())

    def run(self, ks):
        """The failures of cases ks, run on all workers."""
        todo, failures = queue.Queue(), []
        for k in ks:
            todo.put(k)

        def drain(slot):
            while True:
                try:
                    k = todo.get_nowait()
                except queue.Empty:
                    return
                f = self._run(slot, k)
                if f:
                    with self.lock:
                        failures.append(f)

        threads = [threading.Thread(target=drain, args=(s,)) for s in range(len(self.procs))]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        return failures

    def close(self):
        for slot, pr in enumerate(self.procs):
            if pr is not None:
                pr[0].stdin.close()
                pr[0].wait(timeout=30)
                pr[1].close()
                self.procs[slot] = None


@pytest.fixture(scope="module")
def pool(tmp_path_factory):
    root = str(tmp_path_factory.mktemp("sweep"))
    hs.setup(root)
    p = Pool(root, WORKERS)
    t = time.monotonic()
    yield p
    p.close()
    slow = sorted(p.seconds.items(), key=lambda kv: -kv[1])[:5]
    print("\nsweep python: %d targets, %d cases, %.0f s; slowest: %s" % (
        len(TARGETS), len(p.seconds), time.monotonic() - t,
        ", ".join("%s %.1f s" % ("/".join(str(c) for c in case if c), s) for case, s in slow)))


def test_every_public_call_has_a_baseline():
    """A function, method or settings class added to the package without a baseline in
    hostile_sweep.BASE (nor arguments-free, nor EXEMPT) is not swept: that fails here."""
    missing = [t for t in TARGETS if not hs.baseline(t, TARGETS)]
    assert not missing, "no baseline in hostile_sweep.BASE for: " + ", ".join(missing)
    stale = [t for t in hs.BASE if t not in TARGETS]
    assert not stale, "baselines of calls the package no longer has: " + ", ".join(stale)


def test_the_surface_is_read_from_the_bindings():
    """The sweep reads the bindings' own signatures: the calls named here are among them with
    the parameters they declare (a parser that found nothing would sweep nothing)."""
    assert len(TARGETS) > 80
    assert [p.name for p in TARGETS["simulate"]] == ["luminaire", "out", "knobs", "size",
                                                     "strength"]
    assert {p.name: p.kind for p in TARGETS["LightField.radiance[1]"]} == {
        "origin": "vec", "direction": "vec", "channel": "int"}
    assert "c_step_deg" in [p.name for p in TARGETS["IesExportOptions.fields"]]
    assert len(CASES) > 1000


def test_the_sweep_reports_what_it_must(tmp_path, monkeypatch):
    """The rules and the pool can fail: a NaN returned, a NaN accepted, an exception that is
    no refusal, a message naming nothing, a crash and a hang are each reported."""
    def bad(x):
        if x == "nan":
            return math.nan
        if x == "runtime":
            raise RuntimeError("boom")
        if x == "vague":
            raise ValueError("no such file")
        return 1.0

    targets = {"bad": [hs.Param("x", "any", False)], "lax": [hs.Param("x", "float", False)]}
    monkeypatch.setitem(hs.BASE, "bad", hs.Call(lambda E: bad, lambda E: dict(x="ok")))
    monkeypatch.setitem(hs.BASE, "lax", hs.Call(lambda E: lambda x: 1.0, lambda E: dict(x=1.0)))
    def judge(target, value, name="v"):
        monkeypatch.setattr(hs, "HOSTILE", [(name, value)])
        return hs.judge(None, targets, (target, "x", name))

    assert hs.judge(None, targets, ("bad", None, None)) is None
    assert "returned a non-finite value: result = nan" in judge("bad", "nan")
    assert "accepted NaN" in judge("lax", math.nan, "nan")
    assert "raised RuntimeError (not a refusal" in judge("bad", "runtime")
    assert "the message names neither" in judge("bad", "vague")
    crash = [sys.executable, "-c", "import os, signal, sys; sys.stdin.readline(); "
             "os.kill(os.getpid(), signal.SIGSEGV)"]
    failures = Pool(str(tmp_path), 1, crash).run([0])
    assert len(failures) == 1 and "the worker died (exit -11)" in failures[0]
    hang = [sys.executable, "-c", "import sys, time; sys.stdin.readline(); time.sleep(30)"]
    failures = Pool(str(tmp_path), 1, hang, timeout=1).run([0])
    assert len(failures) == 1 and "hang (no answer in 1 s)" in failures[0]


@pytest.mark.parametrize("target", sorted(t for t in TARGETS if hs.baseline(t, TARGETS)))
def test_hostile_values(pool, target):
    failures = pool.run([k for k, c in enumerate(CASES) if c[0] == target])
    assert not failures, "\n".join(failures)
