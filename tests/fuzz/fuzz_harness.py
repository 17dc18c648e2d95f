"""Fork-isolated runner of the fuzz suite: runs ``fn(example)`` in a forked child with a time
and memory limit and classifies what happened, so that an abort, a hang or a Rust panic is a
test failure instead of the end of the test session.

Outcomes (:class:`Outcome.kind`)
--------------------------------
Passing:

``ok``
    ``fn`` returned. A :class:`maglev.Result` is checked for NaN/inf in its channels: they are
    allowed only when ``Result.status`` says the run did not complete (``status.completed`` is
    False); otherwise the outcome is ``nonfinite``. Any other value is checked for NaN/inf in
    its floats, arrays, data frames, sequences and dataclass fields.
``refused``
    ``fn`` raised a :class:`maglev.MaglevError` (not :class:`maglev.InternalError`) whose
    message names one of the example's parameters (see *naming*), or a ``TypeError`` raised by
    maglev's own Python code (its innermost frame lies in the ``maglev`` package) that names
    one: a deliberate check with a clear message.

Failing:

``crashed``
    The child died without reporting: a signal (SIGABRT from a Rust abort such as a failed
    allocation, SIGSEGV …) or an exit code. ``detail`` carries the tail of its stderr.
``hung``
    No report within ``timeout`` seconds; the child is killed.
``panicked``
    A ``pyo3_runtime.PanicException`` (a ``BaseException``) or :class:`maglev.InternalError`
    (a panic the core caught) reached Python.
``nonfinite``
    A value with NaN/inf, or a Result with NaN/inf whose ``status`` is missing or completed.
``unnamed``
    A maglev error whose message names none of the example's parameters.
``foreign``
    Any other exception: TypeError/ValueError/OverflowError/ZeroDivisionError/KeyError/
    MemoryError … from inside NumPy, SciPy or maglev's arithmetic, a ``ValueError`` that is
    not an ``InvalidParameterError``, a ``SystemExit``.
``stray_warning``
    ``fn`` succeeded or refused but issued a warning that is not a ``maglev`` warning (e.g.
    NumPy's "overflow encountered"): the suite runs with ``filterwarnings = error``, so such
    a warning is an error for a user's test suite too.
``refused_valid``
    With ``expect_ok=True`` (inputs valid by construction), any refusal.

Naming
------
A message names a parameter if it contains one of ``names`` as a whole word: not preceded or
followed by a letter, digit or underscore (``names`` are the example's keywords, element
names and field names; ``elements[spring].stiffness`` names ``spring`` and ``stiffness``).

Profiles
--------
Fast (default, CI): few examples per test, ``derandomize=True`` (reproducible), fail on the
first failing example, 20 s per example. Long (``pytest --fuzz-long`` or
``MAGLEV_FUZZ_LONG=1``): examples × ``MAGLEV_FUZZ_FACTOR`` (default 20), random seeds, every
distinct finding is collected (and appended as a JSON line to ``MAGLEV_FUZZ_LOG`` if set) and
the test fails at its end listing them. ``MAGLEV_FUZZ_TIMEOUT`` [s] overrides the timeout,
``MAGLEV_FUZZ_MEMORY`` [MiB] the child's extra address space (default 2048).

One fork per example costs a few milliseconds here (the child inherits the imported maglev,
NumPy and SciPy), far below the run itself, so examples are not batched.
"""

from __future__ import annotations

import dataclasses
import faulthandler
import json
import math
import numbers
import os
import pickle
import re
import resource
import select
import signal
import sys
import tempfile
import time
import traceback
import warnings
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, settings

OK = "ok"
REFUSED = "refused"
CRASHED = "crashed"
HUNG = "hung"
PANICKED = "panicked"
NONFINITE = "nonfinite"
UNNAMED = "unnamed"
FOREIGN = "foreign"
STRAY_WARNING = "stray_warning"
REFUSED_VALID = "refused_valid"

PASSING = frozenset({OK, REFUSED})

MAGLEV_DIR = None  # the maglev package directory, set on first use


def long_profile() -> bool:
    """Whether the long profile is on (``--fuzz-long`` sets ``MAGLEV_FUZZ_LONG=1``)."""
    return os.environ.get("MAGLEV_FUZZ_LONG", "") not in ("", "0")


def default_timeout() -> float:
    """Seconds per example: ``MAGLEV_FUZZ_TIMEOUT``, default 20."""
    return float(os.environ.get("MAGLEV_FUZZ_TIMEOUT", "20"))


def warm_up() -> None:
    """Imports in this (parent) process what maglev loads on first use (its lazy names and
    submodules, pandas, SciPy's parts), so that each forked child inherits them instead of
    paying the import again (about a second per child otherwise)."""
    import importlib

    import maglev

    for name in getattr(maglev, "__all__", ()):
        getattr(maglev, name, None)
    for module in (
        "maglev.control",
        "maglev.result",
        "maglev.io",
        "maglev.scenarios.running",
        "pandas",
        "scipy.fft",
        "scipy.integrate",
        "scipy.interpolate",
        "scipy.linalg",
        "scipy.optimize",
        "scipy.signal",
    ):
        try:
            importlib.import_module(module)
        except ImportError:
            pass


# --------------------------------------------------------------------------------------------
# the outcome
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Outcome:
    """What one example did. ``kind`` is one of the module's outcome names; ``detail`` a
    one-line description; ``exc_type`` the exception's qualified name (or None); ``message``
    its text; ``where`` its innermost frame; ``status`` the Result's status kind (or None);
    ``warnings`` the warnings issued (``Category: text``); ``seconds`` the wall time."""

    kind: str
    detail: str = ""
    exc_type: str | None = None
    message: str = ""
    where: str = ""
    status: str | None = None
    warnings: tuple[str, ...] = ()
    seconds: float = 0.0
    trace: str = ""

    @property
    def failed(self) -> bool:
        return self.kind not in PASSING

    def signature(self) -> str:
        """A key that groups outcomes of the same cause: kind, exception type, innermost
        frame and the message with its numbers and quoted values blanked."""
        text = self.message or self.detail
        text = re.sub(r"'[^']*'|\"[^\"]*\"", "'…'", text)
        text = re.sub(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?|nan|inf", "#", text)
        text = re.sub(r"\[[^\]]*\]", "[…]", text)
        return f"{self.kind} | {self.exc_type} | {self.where} | {text[:160]}"

    def describe(self) -> str:
        lines = [f"{self.kind}: {self.detail}"]
        if self.where:
            lines.append(f"  at {self.where}")
        if self.warnings:
            lines.append(f"  warnings: {list(self.warnings)}")
        if self.trace:
            lines.append("  " + self.trace.strip().replace("\n", "\n  "))
        return "\n".join(lines)


# --------------------------------------------------------------------------------------------
# child side: run and summarise
# --------------------------------------------------------------------------------------------
_WARM = []


def _warm() -> None:
    if not _WARM:
        warm_up()
        _WARM.append(True)


def _maglev_dir() -> str:
    global MAGLEV_DIR
    if MAGLEV_DIR is None:
        import maglev

        MAGLEV_DIR = os.path.dirname(os.path.abspath(maglev.__file__))
    return MAGLEV_DIR


def _nonfinite_paths(value, path: str = "value", depth: int = 0) -> list[str]:
    """Paths of the NaN/inf entries found in ``value`` (floats, arrays, frames, containers,
    dataclasses), up to a small depth."""
    if depth > 4:
        return []
    if isinstance(value, bool | str | bytes) or value is None:
        return []
    if isinstance(value, numbers.Number):
        try:
            return [] if np.all(np.isfinite(complex(value))) else [path]
        except (TypeError, ValueError, OverflowError):
            return []
    if isinstance(value, np.ndarray):
        if value.dtype.kind in "fc" and value.size and not np.all(np.isfinite(value)):
            return [f"{path}{list(value.shape)}"]
        return []
    if hasattr(value, "to_numpy") and hasattr(value, "columns"):  # a pandas DataFrame
        return [
            f"{path}[{c!r}]"
            for c in value.columns
            if value[c].dtype.kind in "fc" and not np.all(np.isfinite(value[c].to_numpy()))
        ]
    if isinstance(value, Mapping):
        out = []
        for k, v in list(value.items())[:64]:
            out += _nonfinite_paths(v, f"{path}[{k!r}]", depth + 1)
        return out
    if isinstance(value, list | tuple):
        out = []
        for k, v in enumerate(value[:64]):
            out += _nonfinite_paths(v, f"{path}[{k}]", depth + 1)
        return out
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        out = []
        for f in dataclasses.fields(value):
            if not f.name.startswith("_"):
                out += _nonfinite_paths(getattr(value, f.name, None), f"{path}.{f.name}", depth + 1)
        return out
    return []


from maglev.result import ARRAY_CHANNELS as RESULT_CHANNELS  # noqa: E402


def summarise(value) -> dict:
    """A picklable summary of what ``fn`` returned: its type, a short text, NaN/inf paths
    and, for a Result, its status and events."""
    import maglev

    if isinstance(value, maglev.Result):
        bad = []
        for key in RESULT_CHANNELS:
            arr = getattr(value, key, None)
            if isinstance(arr, np.ndarray) and arr.size and not np.all(np.isfinite(arr)):
                bad.append(key)
        for body, channels in value.bodies.items():
            for key, arr in channels.items():
                if arr.size and not np.all(np.isfinite(arr)):
                    bad.append(f"bodies[{body}].{key}")
        extra = value.meta.get("sensor_acceleration")
        if isinstance(extra, np.ndarray) and extra.size and not np.all(np.isfinite(extra)):
            bad.append("meta['sensor_acceleration']")
        status = getattr(value, "status", None)
        kind = None if status is None else str(getattr(status, "kind", status))
        completed = None if status is None else bool(getattr(status, "completed", False))
        events = sorted({e.kind for e in value.events})
        text = f"Result n={value.t.size} status={kind} events={events}"
        return {
            "type": "Result",
            "text": text,
            "nonfinite": bad,
            "status": kind,
            "completed": completed,
            "result_warnings": [str(w) for w in getattr(value, "warnings", ())][:5],
        }
    text = repr(value)
    return {
        "type": type(value).__name__,
        "text": text[:200],
        "nonfinite": _nonfinite_paths(value)[:8],
        "status": None,
        "completed": None,
        "result_warnings": [],
    }


def describe_exception(exc: BaseException) -> dict:
    """A picklable description of ``exc``: its type, whether it is a maglev error, a panic or
    an internal error, its message and innermost frame (and whether that lies in maglev)."""
    import maglev

    tb = traceback.extract_tb(exc.__traceback__)
    last = tb[-1] if tb else None
    where = f"{last.filename}:{last.lineno} in {last.name}" if last else ""
    in_maglev = bool(last) and os.path.abspath(last.filename).startswith(_maglev_dir())
    if last:
        where = where.replace(os.path.dirname(_maglev_dir()) + os.sep, "")
    cls = type(exc)
    return {
        "type": f"{cls.__module__}.{cls.__qualname__}",
        "name": cls.__name__,
        "message": str(exc)[:2000],
        "where": where,
        "in_maglev": in_maglev,
        "maglev_error": isinstance(exc, maglev.MaglevError),
        "internal": isinstance(exc, maglev.InternalError),
        "panic": cls.__name__ == "PanicException",
        "type_error": isinstance(exc, TypeError),
        "trace": "".join(traceback.format_list(tb[1:][-6:]))[-3000:],
    }


def _is_maglev_warning(category: type) -> bool:
    import maglev

    root = getattr(maglev, "MaglevWarning", None)
    if root is not None and issubclass(category, root):
        return True
    return category.__module__.split(".")[0] == "maglev"


def _child_main(fn, example, out_fd: int, log_fd: int, memory_mib: float) -> None:
    """In the child: limit memory, send stdout/stderr to the log, run, report, exit."""
    try:
        os.dup2(log_fd, 1)
        os.dup2(log_fd, 2)
        faulthandler.enable(file=2)
        if memory_mib > 0:
            with open("/proc/self/statm") as f:
                vsize = int(f.read().split()[0]) * resource.getpagesize()
            limit = vsize + int(memory_mib * 2**20)
            _, hard = resource.getrlimit(resource.RLIMIT_AS)
            if hard != resource.RLIM_INFINITY:
                limit = min(limit, hard)
            resource.setrlimit(resource.RLIMIT_AS, (limit, hard))
        report: dict = {}
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                value = fn(example)
            except BaseException as exc:  # a Rust panic is a BaseException
                report["raised"] = describe_exception(exc)
            else:
                report["returned"] = summarise(value)
        report["warnings"] = [
            (f"{w.category.__name__}: {str(w.message)[:300]}", _is_maglev_warning(w.category))
            for w in caught[:20]
        ]
        data = pickle.dumps(report)
    except BaseException as exc:  # the harness itself failed in the child
        data = pickle.dumps({"harness_error": f"{type(exc).__name__}: {exc}"})
    try:
        view = memoryview(data)
        while view:
            n = os.write(out_fd, view)
            view = view[n:]
        sys.stdout.flush()
        sys.stderr.flush()
    finally:
        os._exit(0)


# --------------------------------------------------------------------------------------------
# parent side
# --------------------------------------------------------------------------------------------
def names_in(message: str, names: Iterable[str]) -> list[str]:
    """The ``names`` that ``message`` contains as whole words."""
    found = []
    for name in names:
        name = str(name)
        if name and re.search(rf"(?<![A-Za-z0-9_]){re.escape(name)}(?![A-Za-z0-9_])", message):
            found.append(name)
    return found


def classify(
    report: dict | None,
    names: Iterable[str],
    *,
    expect_ok: bool = False,
    seconds: float = 0.0,
) -> Outcome:
    """The :class:`Outcome` of a child's ``report`` (None: it reported nothing)."""
    names = list(names)
    caught = report.get("warnings", []) if report else []
    warned = tuple(text for text, _ in caught)
    if report is None:
        return Outcome(CRASHED, "no report", seconds=seconds)
    if "harness_error" in report:
        return Outcome(CRASHED, f"harness error in the child: {report['harness_error']}")
    if "raised" in report:
        e = report["raised"]
        common = dict(
            exc_type=e["type"],
            message=e["message"],
            where=e["where"],
            warnings=warned,
            seconds=seconds,
            trace=e["trace"],
        )
        head = f"{e['name']}: {e['message'][:300]}"
        if e["panic"] or e["internal"]:
            return Outcome(PANICKED, head, **common)
        named = names_in(e["message"], names)
        deliberate = e["maglev_error"] or (e["type_error"] and e["in_maglev"])
        if deliberate and not named:
            kind = UNNAMED if e["maglev_error"] else FOREIGN
            return Outcome(kind, head + f"  (names none of {sorted(names)[:12]})", **common)
        if not deliberate:
            return Outcome(FOREIGN, head, **common)
        if expect_ok:
            return Outcome(REFUSED_VALID, head, **common)
        outcome = Outcome(REFUSED, head, **{**common, "trace": ""})
    else:
        r = report["returned"]
        stopped = r["status"] is not None and r["completed"] is False
        if r["nonfinite"] and not stopped:
            why = "no Result.status" if r["type"] == "Result" and r["status"] is None else "status"
            return Outcome(
                NONFINITE,
                f"{r['text']}: NaN/inf in {r['nonfinite'][:6]} ({why})",
                status=r["status"],
                warnings=warned,
                seconds=seconds,
            )
        outcome = Outcome(OK, r["text"], status=r["status"], warnings=warned, seconds=seconds)
    stray = [text for text, ours in caught if not ours]
    if stray:
        return dataclasses.replace(
            outcome, kind=STRAY_WARNING, detail=f"{stray[0]} ({outcome.detail})"
        )
    return outcome


def run_isolated(
    fn: Callable,
    example,
    names: Iterable[str] = (),
    *,
    timeout: float | None = None,
    expect_ok: bool = False,
    memory_mib: float | None = None,
) -> Outcome:
    """Runs ``fn(example)`` in a forked child and returns its :class:`Outcome`.

    Parameters
    ----------
    fn : callable
        Called with ``example`` in the child; its return value is summarised there.
    example : any
        The input (inherited by the child: no pickling).
    names : iterable of str
        Parameter names a refusal must mention (see the module docstring).
    timeout : float or None
        Seconds before the child counts as hung and is killed; default
        :func:`default_timeout`.
    expect_ok : bool
        The example is valid by construction: a refusal fails (``refused_valid``).
    memory_mib : float or None
        Extra address space the child may map [MiB]; default ``MAGLEV_FUZZ_MEMORY`` or 2048
        (0: unlimited). An allocation beyond it fails fast instead of swapping the machine.
    """
    timeout = default_timeout() if timeout is None else float(timeout)
    if memory_mib is None:
        memory_mib = float(os.environ.get("MAGLEV_FUZZ_MEMORY", "2048"))
    _maglev_dir()
    _warm()
    read_fd, write_fd = os.pipe()
    log = tempfile.TemporaryFile()
    sys.stdout.flush()
    sys.stderr.flush()
    start = time.monotonic()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)  # fork in a threaded process
        pid = os.fork()
    if pid == 0:  # pragma: no cover - the child
        os.close(read_fd)
        _child_main(fn, example, write_fd, log.fileno(), memory_mib)
    os.close(write_fd)
    chunks: list[bytes] = []
    hung = False
    done = False
    try:
        deadline = start + timeout
        while True:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                hung = True
                break
            ready, _, _ = select.select([read_fd], [], [], remaining)
            if not ready:
                continue
            chunk = os.read(read_fd, 1 << 16)
            if not chunk:
                break
            chunks.append(chunk)
        done = True
    finally:
        os.close(read_fd)
        if hung or not done:  # timed out, or interrupted (e.g. Ctrl-C): no orphan left
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        _, status = os.waitpid(pid, 0)
    seconds = time.monotonic() - start
    log.seek(0)
    head = log.read(6000).decode("utf-8", "replace").strip()
    log.close()
    # Rust's panic or abort message comes first; the stacks (Rust's, faulthandler's) follow.
    tail = "\n".join(head.splitlines()[:14])
    if hung:
        return Outcome(HUNG, f"no result within {timeout:g} s (killed)", seconds=seconds)
    report = None
    if chunks:
        try:
            report = pickle.loads(b"".join(chunks))
        except Exception:
            report = None
    if report is None:
        if os.WIFSIGNALED(status):
            sig = signal.Signals(os.WTERMSIG(status)).name
            detail = f"killed by {sig}"
        else:
            detail = f"exit code {os.WEXITSTATUS(status)}"
        first = next((ln for ln in tail.splitlines() if ln.strip()), "")
        return Outcome(
            CRASHED, f"{detail}: {first[:200]}", message=first, seconds=seconds, trace=tail
        )
    return classify(report, names, expect_ok=expect_ok, seconds=seconds)


# --------------------------------------------------------------------------------------------
# profiles, collection of findings
# --------------------------------------------------------------------------------------------
@dataclass
class _Collector:
    test: str
    seen: dict[str, dict] = field(default_factory=dict)
    counts: dict[str, int] = field(default_factory=dict)
    seconds: float = 0.0


_COLLECTORS: list[_Collector] = []


def fuzz_settings(examples: int, *, long_examples: int | None = None) -> settings:
    """Hypothesis settings of the active profile: ``examples`` derandomized (fast), or
    ``long_examples`` (default ``examples × MAGLEV_FUZZ_FACTOR``) random ones (long). No
    shrinking (a hang would be re-run for each shrink step) and no example database."""
    common = dict(
        deadline=None,
        database=None,
        phases=(Phase.explicit, Phase.generate),
        suppress_health_check=list(HealthCheck),
        report_multiple_bugs=False,
    )
    if long_profile():
        factor = float(os.environ.get("MAGLEV_FUZZ_FACTOR", "20"))
        n = long_examples if long_examples is not None else int(examples * factor)
        return settings(max_examples=max(1, n), derandomize=False, **common)
    return settings(max_examples=examples, derandomize=True, **common)


def fuzz(examples: int, *, long_examples: int | None = None):
    """Decorator of a fuzz test: applies :func:`fuzz_settings` over an ``@given`` test and,
    in the long profile, collects every distinct failing outcome that :func:`check` records,
    failing at the end with the list (the fast profile fails at the first)."""

    def decorate(test):
        inner = fuzz_settings(examples, long_examples=long_examples)(test)

        def wrapper():
            collector = _Collector(test.__name__)
            _COLLECTORS.append(collector)
            start = time.monotonic()
            try:
                inner()
            finally:
                _COLLECTORS.pop()
                path = os.environ.get("MAGLEV_FUZZ_LOG")
                if path:
                    with open(path, "a") as f:
                        record = {
                            "test": test.__name__,
                            "summary": collector.counts,
                            "examples": sum(collector.counts.values()),
                            "distinct_findings": len(collector.seen),
                            "seconds": round(time.monotonic() - start, 2),
                            "profile": "long" if long_profile() else "fast",
                        }
                        f.write(json.dumps(record) + "\n")
            if collector.seen:
                lines = [f"{len(collector.seen)} distinct finding(s) in {test.__name__}:"]
                for sig, f in collector.seen.items():
                    lines.append(f"- [{f['count']}x] {sig}\n    example: {f['example']}")
                pytest.fail("\n".join(lines), pytrace=False)

        wrapper.__name__ = test.__name__
        wrapper.__qualname__ = test.__qualname__
        wrapper.__doc__ = test.__doc__
        wrapper.__module__ = test.__module__
        wrapper.fuzz_inner = inner
        return wrapper

    return decorate


def check(outcome: Outcome, example, call: str = "") -> Outcome:
    """Fails (fast profile) or records (long profile) a failing ``outcome`` of ``example``;
    ``call`` is the expression that reproduces it (e.g. ``conveyor_liftoff(**example)``)."""
    __tracebackhide__ = True
    if _COLLECTORS:
        counts = _COLLECTORS[-1].counts
        counts[outcome.kind] = counts.get(outcome.kind, 0) + 1
    if not outcome.failed:
        return outcome
    text = f"{outcome.describe()}\n  example: {example!r}"
    if call:
        text += f"\n  reproduce: {call}"
    if long_profile() and _COLLECTORS:
        collector = _COLLECTORS[-1]
        sig = outcome.signature()
        entry = collector.seen.get(sig)
        if entry is None:
            entry = {"count": 0, "example": repr(example)[:1500]}
            collector.seen[sig] = entry
            path = os.environ.get("MAGLEV_FUZZ_LOG")
            if path:
                with open(path, "a") as f:
                    record = {
                        "test": collector.test,
                        "signature": sig,
                        "kind": outcome.kind,
                        "detail": outcome.detail[:1000],
                        "where": outcome.where,
                        "exc_type": outcome.exc_type,
                        "example": repr(example)[:3000],
                        "call": call,
                        "trace": outcome.trace[-2000:],
                        "seconds": round(outcome.seconds, 3),
                    }
                    f.write(json.dumps(record) + "\n")
        entry["count"] += 1
        return outcome
    raise AssertionError(text)


def finite_float(x) -> bool:
    """Whether ``x`` is a real number with a finite value."""
    return isinstance(x, numbers.Real) and math.isfinite(float(x))
