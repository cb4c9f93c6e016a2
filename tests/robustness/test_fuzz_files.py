"""Fuzzing the command line with generated vehicle, scenario, mission and sweep files.

The property (the reliability issue): for every generated file the command exits 0, 1 or
2 (never 3, never a crash), prints no traceback, and leaves no output that looks valid
behind when it fails or is killed. Exit 0 and 1 of ``run`` and ``mission`` leave one whole
result (its ``.hugsim-result`` marker lists exactly its files, by SHA-256) whose
``summary.json`` says ``"valid": true`` for 0 and ``"valid": false`` for 1; a sweep that
exits 0 leaves its netCDF file; ``vehicle validate`` and ``show`` write nothing.

How a case runs. Hypothesis (``derandomize=True``: a fixed seed; no database) generates
it (``strategies.py``: valid built-in files perturbed field by field, as bytes, or on the
command line); its files are written into an empty folder, and its commands run there
through ``hugsim.cli.main`` as the console script would: Python's default warning
filters (not pytest's ``error::RuntimeWarning``), about 1000 frames of recursion below
``main``, an exception that escapes ``main`` printed with exit 1. They run in one of two
workers forked from the test process after a warm-up (the numba kernels are loaded; a
worker runs 100 cases, then is replaced), each in its own process group with an
address-space limit (``HUGSIM_FUZZ_MEMORY_MB`` above this process, default 2048) so that a
file asking for a huge output grid fails there instead of exhausting the machine. A case
still running after ``HUGSIM_FUZZ_TIMEOUT_S`` (default 2 s; a valid case takes 0.3 s at
most) is killed with its worker (SIGKILL), a killed run whose folder is checked like any
other (a kill that lands after the run published its one whole result, between the
result's rename and the process's exit, leaves that result, which is then no leftover);
it is reported as a timeout, not a failure, and later cases with one of its very
small or very large values in the same field are skipped, so that one slow class cannot
eat the budget. A case already tried (same files, same commands) is not tried again.

Every violation is recorded, not raised at once: each kind's test tries all its cases,
then fails listing every distinct failure (the problem, the command, the exception and
where it was raised, and the simplest perturbation that gave it). Counts and findings
are printed in the terminal summary (``conftest.py``); ``HUGSIM_FUZZ_REPORT=FILE`` also
writes them as JSON and ``HUGSIM_FUZZ_SAVE=DIR`` keeps the files of each distinct failure
with a README (the command to rerun there).

Budget: ``HUGSIM_FUZZ_CASES`` distinct cases per kind (default 1000; the test fails if
fewer were tried), out of at most ``HUGSIM_FUZZ_EXAMPLES`` generated (default twice as
many; Hypothesis repeats itself), within ``HUGSIM_FUZZ_BUDGET_S`` seconds per kind
(default 120, a ceiling: 20-50 s are needed on the project's 2-core machine).
"""

from __future__ import annotations

import contextlib
import gc
import hashlib
import io
import json
import os
import re
import resource
import select
import shutil
import signal
import sys
import tempfile
import time
import traceback
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import pytest
from hypothesis import HealthCheck, Phase, example, given, settings

from hugsim.cli import main

try:  # tests/robustness as a package, or as a plain folder (pytest's rootdir layout)
    from . import strategies as S
except ImportError:
    import strategies as S

CASES = int(os.environ.get("HUGSIM_FUZZ_CASES", "1000"))
EXAMPLES = int(os.environ.get("HUGSIM_FUZZ_EXAMPLES", str(2 * CASES)))
BUDGET_S = float(os.environ.get("HUGSIM_FUZZ_BUDGET_S", "120"))
TIMEOUT_S = float(os.environ.get("HUGSIM_FUZZ_TIMEOUT_S", "2"))
MEMORY_MB = int(os.environ.get("HUGSIM_FUZZ_MEMORY_MB", "2048"))
WORKERS = int(os.environ.get("HUGSIM_FUZZ_WORKERS", str(min(2, os.cpu_count() or 1))))
RECYCLE = 100  # jobs a worker runs before it is replaced by a fresh fork
ALLOWED_EXIT = {0, 1, 2}
MARKER = ".hugsim-result"
RESULT_FILE = "result.json"

FUZZ_SETTINGS = settings(
    max_examples=EXAMPLES, derandomize=True, database=None, deadline=None,
    phases=[Phase.explicit, Phase.generate], suppress_health_check=list(HealthCheck),
    print_blob=False,
)


# ---------------------------------------------------------------------------------------
# the child: one case's commands, as the console script runs them
# ---------------------------------------------------------------------------------------

def _python_default_warnings() -> None:
    """The warning filters of ``python -m hugsim.cli`` without -W options."""
    warnings.resetwarnings()
    warnings.simplefilter("ignore", ResourceWarning)
    warnings.simplefilter("ignore", ImportWarning)
    warnings.simplefilter("ignore", PendingDeprecationWarning)
    warnings.simplefilter("ignore", DeprecationWarning)
    warnings.filterwarnings("default", category=DeprecationWarning, module="__main__")


def _stack_depth() -> int:
    depth, frame = 0, sys._getframe()
    while frame is not None:
        depth, frame = depth + 1, frame.f_back
    return depth


def _clip(text: str, head: int = 4000, tail: int = 12000) -> str:
    """A long output's beginning and end (a RecursionError prints 1000 frames)."""
    if len(text) <= head + tail:
        return text
    return text[:head] + "\n[... clipped by the fuzzing harness ...]\n" + text[-tail:]


def _print_warning(message, category, filename, lineno, file=None, line=None):
    """Python's own way of showing a warning (pytest records them instead)."""
    sys.stderr.write(warnings.formatwarning(message, category, filename, lineno, line))


def _run_commands(commands: list[list[str]], progress: Path | None = None) -> list[dict]:
    """Run each command through ``main`` as the console script would; its exit code and
    output (written to ``progress`` after each command, if given)."""
    results = []
    with warnings.catch_warnings():
        _python_default_warnings()
        warnings.showwarning = _print_warning
        limit = sys.getrecursionlimit()
        sys.setrecursionlimit(_stack_depth() + 1000)
        try:
            for argv in commands:
                out, err = io.StringIO(), io.StringIO()
                with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
                    try:
                        code = main(list(argv))
                    except SystemExit as exc:  # argparse
                        code = exc.code if isinstance(exc.code, int) else (
                            0 if exc.code is None else 1)
                    except BaseException:  # what the interpreter would do with it
                        traceback.print_exc()
                        code = 1
                results.append({"argv": list(argv), "code": code,
                                "stdout": _clip(out.getvalue()),
                                "stderr": _clip(err.getvalue())})
                if progress is not None:
                    tmp = progress.with_suffix(".tmp")
                    tmp.write_text(json.dumps(results))
                    os.replace(tmp, progress)
        finally:
            sys.setrecursionlimit(limit)
    return results


def _child(work: Path, commands: list[list[str]], result_path: Path, memory_limit: int) -> None:
    """One job in a forked child (the warm-up); never returns."""
    try:
        gc.disable()
        os.setpgid(0, 0)
        if memory_limit > 0:
            resource.setrlimit(resource.RLIMIT_AS, (memory_limit, memory_limit))
        os.chdir(work)
        _run_commands(commands, result_path)
    except BaseException:
        with contextlib.suppress(BaseException):
            result_path.with_suffix(".harness").write_text(traceback.format_exc())
    finally:
        os._exit(0)


def _worker(jobs_fd: int, done_fd: int, memory_limit: int) -> None:
    """A forked worker: runs the jobs it is sent (one JSON line each: the folder, the
    commands, the result file), answers "ok" after each; never returns."""
    job = None
    try:
        os.setpgid(0, 0)
        if memory_limit > 0:
            resource.setrlimit(resource.RLIMIT_AS, (memory_limit, memory_limit))
        with os.fdopen(jobs_fd) as jobs, os.fdopen(done_fd, "w") as done:
            for line in jobs:
                job = json.loads(line)
                os.chdir(job["work"])
                try:
                    _run_commands(job["commands"], Path(job["result"]))
                finally:
                    os.chdir("/")
                done.write("ok\n")
                done.flush()
    except BaseException:
        if job is not None:
            with contextlib.suppress(BaseException):
                Path(job["result"]).with_suffix(".harness").write_text(traceback.format_exc())
    finally:
        os._exit(0)


@dataclass
class Worker:
    pid: int
    jobs: object  # the parent's end of the job pipe (a text file)
    done: int  # the parent's end of the answer pipe (a file descriptor)
    job: object = None  # the Job it runs, if any
    served: int = 0


# ---------------------------------------------------------------------------------------
# the parent: fork, time out, check
# ---------------------------------------------------------------------------------------

@dataclass
class Job:
    case: S.Case
    folder: Path
    started: float = 0.0
    pid: int = 0
    killed: bool = False


@dataclass
class Finding:
    kind: str
    problem: str
    command: str
    code: object
    exception: str
    location: str
    case: str
    argv: list
    tail: str
    n_ops: int
    files: dict = field(default_factory=dict)

    @property
    def key(self) -> tuple:
        kind, _, message = self.exception.partition(":")
        shape = re.sub(r"'[^']*'|\"[^\"]*\"|[-+]?\d[\d.eE+-]*", "_", message)
        return (self.kind, self.problem, self.command, kind, shape, self.location)


def _vm_bytes() -> int:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmSize:"):
                return int(line.split()[1]) * 1024
    return 0


_FRAME = re.compile(r'File "([^"]+)", line (\d+), in (\S+)')


def _traceback_facts(text: str) -> tuple[str, str, str]:
    """(exception line, innermost hugsim frame, last lines) of a printed traceback."""
    lines = [ln for ln in text.splitlines() if ln.strip()]
    start = max((i for i, ln in enumerate(lines) if ln.startswith("Traceback")), default=None)
    if start is None:
        return "", "", "\n".join(lines[-6:])
    block = lines[start:]
    skip = ("Traceback", "During handling", "The above exception", "hugsim:", "[... clipped")
    exc = next((ln for ln in reversed(block) if not ln.startswith((" ", "^")) and
                not ln.startswith(skip)), "")
    frames = [m.groups() for m in _FRAME.finditer("\n".join(block))]
    own = [f for f in frames if "/hugsim/" in f[0]] or frames
    where = ""
    if own:
        path, line, func = own[-1]
        where = f"{path.split('/hugsim/')[-1] if '/hugsim/' in path else path}:{line} {func}"
    tail = "\n".join(ln for ln in block[-8:] if not ln.startswith("hugsim: internal error"))
    return exc, where, tail



def _published_whole(folder: Path) -> bool:
    """Whether ``folder`` holds one whole result: its marker lists exactly the files there,
    each with the SHA-256 it has, and a readable summary.json."""
    try:
        listed = json.loads((folder / MARKER).read_text()).get("files", {})
        present = {p.name for p in folder.iterdir() if p.name != MARKER}
        json.loads((folder / "summary.json").read_text())
    except (OSError, ValueError, AttributeError):
        return False
    return set(listed) == present and all(
        hashlib.sha256((folder / name).read_bytes()).hexdigest() == digest
        for name, digest in listed.items())

class Fuzzer:
    """Runs the cases of one kind, WORKERS at a time, and keeps the findings."""

    def __init__(self, kind: str, root: Path):
        self.kind, self.root = kind, root
        self.stats = S.STATS.setdefault(kind, {"tried": 0, "skipped_budget": 0,
                                               "skipped_slow": 0, "skipped_duplicate": 0,
                                               "timeouts": [],
                                               "findings": {}, "exit_codes": {},
                                               "notes": {}, "seconds": 0.0})
        self.workers: list[Worker] = []
        self.slow: set[str] = set()
        self.seen: set[str] = set()
        self.counter = 0
        self.t0 = time.monotonic()

    # -- scheduling

    def submit(self, case: S.Case) -> None:
        if self.stats["tried"] >= CASES:  # enough: the rest is only generated
            return
        if time.monotonic() - self.t0 > BUDGET_S:
            self.stats["skipped_budget"] += 1
            return
        digest = hashlib.sha1(repr((sorted(case.files.items()), case.commands)).encode())
        if digest.hexdigest() in self.seen:  # the same files and commands again
            self.stats["skipped_duplicate"] += 1
            return
        worker = self._idle_worker()
        if any(sig in self.slow for sig in case.signatures):  # (after the wait: a case
            self.stats["skipped_slow"] += 1  # that just timed out may have marked it)
            return
        self.seen.add(digest.hexdigest())
        self.counter += 1
        folder = self.root / f"case{self.counter:05d}"
        work = folder / "work"
        work.mkdir(parents=True)
        for name, content in case.files.items():
            if content is None:
                (work / name).mkdir()
            else:
                (work / name).write_bytes(content)
        worker.job = Job(case, folder, time.monotonic(), worker.pid)
        worker.jobs.write(json.dumps({"work": str(work), "commands": case.commands,
                                      "result": str(folder / RESULT_FILE)}) + "\n")
        worker.jobs.flush()
        self.stats["tried"] += 1

    def _idle_worker(self) -> Worker:
        while True:
            idle = [w for w in self.workers if w.job is None]
            if idle:
                return idle[0]
            if len(self.workers) < WORKERS:
                return self._spawn()
            self._poll()

    def _spawn(self) -> Worker:
        jobs_r, jobs_w = os.pipe()
        done_r, done_w = os.pipe()
        memory_limit = _vm_bytes() + MEMORY_MB * 2**20 if MEMORY_MB > 0 else 0
        sys.stdout.flush()
        sys.stderr.flush()
        gc.freeze()  # the worker's collector leaves this process's objects (and pages) alone
        pid = os.fork()
        if pid == 0:
            for w in self.workers:  # the other workers' pipes are not this one's
                with contextlib.suppress(OSError):
                    w.jobs.close()
                    os.close(w.done)
            os.close(jobs_w)
            os.close(done_r)
            _worker(jobs_r, done_w, memory_limit)
        gc.unfreeze()
        os.close(jobs_r)
        os.close(done_w)
        with contextlib.suppress(OSError):
            os.setpgid(pid, pid)
        worker = Worker(pid, os.fdopen(jobs_w, "w"), done_r)
        self.workers.append(worker)
        return worker

    def _retire(self, worker: Worker) -> None:
        """Kill a worker and its process group, and forget it."""
        self._kill_group(worker.pid)
        with contextlib.suppress(OSError):
            worker.jobs.close()
        with contextlib.suppress(OSError):
            os.close(worker.done)
        with contextlib.suppress(ChildProcessError):
            os.waitpid(worker.pid, 0)
        self.workers.remove(worker)

    def drain(self) -> None:
        """Wait for every job to finish (or time out)."""
        while any(w.job is not None for w in self.workers):
            self._poll()
        self.stats["seconds"] += time.monotonic() - self.t0

    def close(self) -> None:
        """End every worker (also after an error)."""
        for worker in list(self.workers):
            self._retire(worker)

    def _poll(self) -> None:
        """Wait for the first busy worker to answer or run out of time, and finish its job."""
        busy = [w for w in self.workers if w.job is not None]
        if not busy:
            return
        deadline = min(w.job.started for w in busy) + TIMEOUT_S
        ready, _, _ = select.select([w.done for w in busy], [], [],
                                    max(0.0, deadline - time.monotonic()))
        for worker in busy:
            job = worker.job
            if worker.done in ready:
                answer = os.read(worker.done, 64)
                worker.job = None
                if answer.startswith(b"ok"):
                    worker.served += 1
                    self._finish(job, 0, self._progress(job))
                    if worker.served >= RECYCLE:
                        self._retire(worker)
                else:  # the worker died: a crash of the job
                    self._kill_group(worker.pid)
                    _, status = os.waitpid(worker.pid, 0)
                    self.workers.remove(worker)
                    self._finish(job, status, self._progress(job))
            elif time.monotonic() - job.started > TIMEOUT_S:
                job.killed = True
                worker.job = None
                self._retire(worker)
                self._finish(job, None, self._progress(job))

    @staticmethod
    def _kill_group(pid: int) -> None:
        for target in (lambda: os.killpg(pid, signal.SIGKILL),
                       lambda: os.kill(pid, signal.SIGKILL)):
            with contextlib.suppress(ProcessLookupError, PermissionError):
                target()

    # -- checks

    @staticmethod
    def _progress(job: Job) -> list[dict]:
        harness = (job.folder / RESULT_FILE).with_suffix(".harness")
        if harness.exists():
            pytest.fail(f"the fuzzing harness failed in the child:\n{harness.read_text()}")
        result_path = job.folder / RESULT_FILE
        return json.loads(result_path.read_text()) if result_path.exists() else []

    def _finish(self, job: Job, status, results: list[dict]) -> None:
        case, work = job.case, job.folder / "work"
        if job.killed:
            self.slow.update(case.slow_suspects)
            self.stats["timeouts"].append(case.describe() + "  argv: "
                                          + " ".join(case.commands[len(results)]
                                                     if len(results) < len(case.commands)
                                                     else case.commands[-1]))
        elif len(results) < len(case.commands):
            sig = os.WTERMSIG(status) if status is not None and os.WIFSIGNALED(status) else None
            argv = case.commands[len(results)]
            self._record(case, "crash", argv, f"signal {sig}", "", "", "")
        took = self.stats.setdefault("seconds_by_exit_code", {})
        last = str(results[-1]["code"]) if results else "none"
        took[last] = took.get(last, 0.0) + time.monotonic() - job.started
        for r in results:
            self.stats["exit_codes"][str(r["code"])] = self.stats["exit_codes"].get(
                str(r["code"]), 0) + 1
            text = r["stdout"] + "\n" + r["stderr"]
            if r["code"] not in ALLOWED_EXIT:
                exc, where, tail = _traceback_facts(r["stderr"])
                self._record(case, f"exit {r['code']}", r["argv"], r["code"], exc, where,
                             tail or r["stderr"][-600:])
            elif "Traceback (most recent call last)" in text:
                exc, where, tail = _traceback_facts(text)
                self._record(case, "traceback", r["argv"], r["code"], exc, where, tail)
            if re.search(r"\w+Warning: ", r["stderr"]) and "hugsim: warning" not in r["stderr"]:
                self._note("a Python warning printed", r["stderr"][-300:])
        self._check_outputs(case, work, results, job.killed)
        shutil.rmtree(job.folder, ignore_errors=True)

    def _check_outputs(self, case: S.Case, work: Path, results: list, killed: bool) -> None:
        inputs = set(case.files)
        written = []
        for dirpath, dirnames, filenames in os.walk(work):
            rel = Path(dirpath).relative_to(work)
            if rel == Path("."):
                dirnames[:] = [d for d in dirnames if d not in inputs]
                filenames = [f for f in filenames if f not in inputs]
            hidden = any(part.startswith(".") for part in rel.parts)
            for name in filenames:
                if name == MARKER and not hidden:
                    written.append(("marker", rel))
                elif not hidden and not name.startswith("."):
                    written.append(("file", rel / name))
        markers = [rel for what, rel in written if what == "marker"]
        files = [rel for what, rel in written if what == "file"]
        codes = [r["code"] for r in results]
        writer = next((r for r in results if r["argv"][0] in ("run", "mission", "sweep")), None)
        succeeded = writer is not None and writer["code"] in (0, 1) and not killed
        argv = writer["argv"] if writer else case.commands[-1]
        if not succeeded:
            if killed and len(markers) == 1 and _published_whole(work / markers[0]) and \
                    all(markers[0] in p.parents for p in files):
                return  # killed after its result was published, before it exited
            if markers or files:
                what = "killed" if killed else f"exit {codes[-1] if codes else '?'}"
                self._record(case, "output left behind", argv, what, "", "",
                             "written: " + ", ".join(str(p) for p in (markers + files)[:8]))
            return
        accounted: set[Path] = set()
        if writer["argv"][0] in ("run", "mission"):
            if len(markers) != 1:
                self._record(case, "result missing" if not markers else "several results",
                             argv, writer["code"], "", "", f"markers: {markers}")
                return
            folder = work / markers[0]
            marker = json.loads((folder / MARKER).read_text())
            listed = set(marker.get("files", {}))
            present = {p.name for p in folder.iterdir() if p.name != MARKER}
            if listed != present:
                self._record(case, "result not whole", argv, writer["code"], "", "",
                             f"listed {sorted(listed)}, present {sorted(present)}")
            for name, digest in marker.get("files", {}).items():
                path = folder / name
                if path.is_file() and hashlib.sha256(path.read_bytes()).hexdigest() != digest:
                    self._record(case, "result not whole", argv, writer["code"], "", "",
                                 f"{name}: SHA-256 differs from the marker")
            try:
                summary = json.loads((folder / "summary.json").read_text())
            except (OSError, ValueError) as exc:
                self._record(case, "result not whole", argv, writer["code"], "", "",
                             f"summary.json: {exc}")
                summary = {"valid": writer["code"] == 0}
            if summary.get("valid") is not (writer["code"] == 0):
                self._record(case, "summary valid flag", argv, writer["code"], "", "",
                             f"exit {writer['code']} but summary.json valid = "
                             f"{summary.get('valid')!r} (status {summary.get('status')!r})")
            accounted = {markers[0] / name for name in present}
        else:
            nc = [p for p in files if p.suffix == ".nc"]
            if writer["code"] == 0 and len(nc) != 1:
                self._record(case, "result missing", argv, writer["code"], "", "",
                             f"netCDF files: {nc}")
            # a sweep's figure beside its file
            accounted = set(nc) | {p.with_suffix(".png") for p in nc}
        stray = [p for p in files if p not in accounted]
        if stray:
            self._record(case, "unexpected files", argv, writer["code"], "", "",
                         ", ".join(map(str, stray[:8])))

    # -- records

    def _note(self, what: str, example_text: str) -> None:
        notes = self.stats["notes"]
        entry = notes.setdefault(what, {"count": 0, "example": example_text})
        entry["count"] += 1

    def _record(self, case, problem, argv, code, exc, where, tail) -> None:
        command = " ".join(argv[:2]) if argv[:1] == ["vehicle"] else argv[0]
        finding = Finding(case.kind, problem, command, code, exc, where, case.describe(),
                          list(argv), tail, len(case.ops))
        found = self.stats["findings"]
        best = found.get(finding.key)
        if best is None:
            finding.files = {k: (v.decode(errors="replace")[:4000] if v is not None else None)
                             for k, v in case.files.items() if k == case.main}
            found[finding.key] = {"finding": finding, "count": 1, "raw": case.files}
            return
        best["count"] += 1
        old = best["finding"]
        if (finding.n_ops, len(finding.case)) < (old.n_ops, len(old.case)):
            best["finding"], best["raw"] = finding, case.files
            finding.files = {k: (v.decode(errors="replace")[:4000] if v is not None else None)
                             for k, v in case.files.items() if k == case.main}

    def report(self) -> str:
        items = sorted(self.stats["findings"].values(),
                       key=lambda e: (e["finding"].command, e["finding"].problem))
        lines = [f"{len(items)} distinct failure(s) in {self.stats['tried']} {self.kind} "
                 "cases:"]
        for e in items:
            f = e["finding"]
            lines.append(f"- [{f.problem}] hugsim {' '.join(f.argv)} (exit {f.code}; "
                         f"{e['count']} case(s))")
            lines.append(f"    case: {f.case}")
            if f.exception:
                lines.append(f"    {f.exception}  at {f.location}")
            elif f.tail:
                lines.append(f"    {f.tail[-300:]}")
        return "\n".join(lines)


def _save(kind: str, stats: dict) -> None:
    out = os.environ.get("HUGSIM_FUZZ_SAVE")
    if out:
        for i, e in enumerate(stats["findings"].values(), 1):
            folder = Path(out) / kind / f"failure{i:02d}"
            folder.mkdir(parents=True, exist_ok=True)
            for name, content in e["raw"].items():
                if content is not None:
                    (folder / name).write_bytes(content)
            f = e["finding"]
            (folder / "README.txt").write_text(
                f"problem: {f.problem}\ncommand: hugsim {' '.join(f.argv)}\nexit: {f.code}\n"
                f"case: {f.case}\ncases: {e['count']}\n{f.exception}\n{f.location}\n\n{f.tail}\n")
    path = os.environ.get("HUGSIM_FUZZ_REPORT")
    if path:
        everything = {}
        if Path(path).exists():
            everything = json.loads(Path(path).read_text())
        everything[kind] = {
            "tried": stats["tried"], "seconds": round(stats["seconds"], 1),
            "skipped_budget": stats["skipped_budget"], "skipped_slow": stats["skipped_slow"],
            "skipped_duplicate": stats["skipped_duplicate"],
            "exit_codes": stats["exit_codes"], "timeouts": stats["timeouts"],
            "notes": stats["notes"], "seconds_by_exit_code": stats.get("seconds_by_exit_code"),
            "findings": [dict(vars(e["finding"]), count=e["count"])
                         for e in stats["findings"].values()],
        }
        Path(path).write_text(json.dumps(everything, indent=1, default=str))


# ---------------------------------------------------------------------------------------
# the tests
# ---------------------------------------------------------------------------------------

def _warm_up(kind: str, root: Path) -> None:
    """Each base case once in this process, so that the forked children find the kernels
    compiled (and the base files are known to be valid: exit 0, no traceback)."""
    for base in S.bases()[kind]:
        case = S.build_case(base, [])
        work = root / f"warm-{base.name}"
        work.mkdir(parents=True)
        for name, content in case.files.items():
            (work / name).write_bytes(content)
        here = Path.cwd()
        os.chdir(work)
        try:
            for argv in case.commands:
                out, err = io.StringIO(), io.StringIO()
                with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
                    code = main(argv)
                assert code == 0, (base.name, argv, err.getvalue())
                assert "Traceback" not in out.getvalue() + err.getvalue()
        finally:
            os.chdir(here)
        shutil.rmtree(work)
    if kind == "sweep" and S.COMPILED_SWEEPS_OK:  # load the parallel kernel once, in a child
        case = S.build_case(S.bases()["sweep"][0],
                            [S.Op("set", ("sweep", "executor"), "compiled",
                                  label="warm-up")])
        work = root / "warm-compiled" / "work"
        work.mkdir(parents=True)
        for name, content in case.files.items():
            (work / name).write_bytes(content)
        pid = os.fork()
        if pid == 0:
            _child(work, case.commands, work.parent / RESULT_FILE, 0)
        _, status = os.waitpid(pid, 0)
        results = json.loads((work.parent / RESULT_FILE).read_text())
        assert [r["code"] for r in results] == [0], results
        shutil.rmtree(work.parent)


@contextlib.contextmanager
def _one_parser():
    """Build hugsim's argument parser once for the whole kind instead of once per command:
    its construction is 6 ms, two thirds of a ``vehicle validate``. An argparse parser
    keeps no state between ``parse_args`` calls, so every command parses exactly as in a
    fresh process. ``HUGSIM_FUZZ_FRESH_PARSER=1`` turns this off."""
    import hugsim.cli as cli

    build = getattr(cli, "_parser", None)
    if build is None or os.environ.get("HUGSIM_FUZZ_FRESH_PARSER"):
        yield
        return
    parser = build()
    cli._parser = lambda: parser
    try:
        yield
    finally:
        cli._parser = build


def _fuzz(kind: str, tmp_path: Path) -> None:
    with _one_parser():
        _fuzz_kind(kind, tmp_path)


def _openmp_started() -> bool:
    """Whether this process has started numba's parallel thread pool."""
    import numba

    try:
        numba.threading_layer()
    except ValueError:  # "Threading layer is not initialized."
        return False
    return True


@contextlib.contextmanager
def _case_folders(tmp_path: Path):
    """Where the cases' folders go: ``HUGSIM_FUZZ_DIR``, else a folder in /dev/shm (a RAM
    file system: creating and removing 3000 folders a kind costs seconds on a disk), else
    pytest's tmp_path. Removed afterwards."""
    chosen = os.environ.get("HUGSIM_FUZZ_DIR")
    shm = Path("/dev/shm")
    if chosen is None and shm.is_dir() and os.access(shm, os.W_OK):
        with contextlib.suppress(OSError):
            if shutil.disk_usage(shm).free > 256 * 2**20:
                chosen = str(shm)
    if chosen is None:
        yield tmp_path / "cases"
        return
    root = Path(tempfile.mkdtemp(prefix="hugsim-fuzz-", dir=chosen))
    try:
        yield root
    finally:
        shutil.rmtree(root, ignore_errors=True)


def _fuzz_kind(kind: str, tmp_path: Path) -> None:
    S.COMPILED_SWEEPS_OK = not _openmp_started()
    _warm_up(kind, tmp_path)
    with _case_folders(tmp_path) as root:
        _fuzz_cases(kind, root)


def _fuzz_cases(kind: str, root: Path) -> None:
    fuzzer = Fuzzer(kind, root)
    known = [c for c in S.known_cases() if c.kind == kind]

    def body(case: S.Case) -> None:
        fuzzer.submit(case)

    for case in known:
        body = example(case)(body)
    try:
        given(S.cases(kind))(FUZZ_SETTINGS(body))()
        fuzzer.drain()
    finally:
        fuzzer.close()
    stats = fuzzer.stats
    _save(kind, stats)
    assert not stats["findings"], fuzzer.report()
    assert stats["tried"] >= CASES, (
        f"only {stats['tried']} distinct {kind} cases tried of {CASES} ({EXAMPLES} generated; "
        f"{stats['skipped_budget']} skipped over the budget of {BUDGET_S:g} s, "
        f"{stats['skipped_slow']} of a slow class, {stats['skipped_duplicate']} duplicates); "
        "raise HUGSIM_FUZZ_BUDGET_S or HUGSIM_FUZZ_EXAMPLES")


@pytest.mark.parametrize("kind", S.KINDS)
def test_fuzz_files(kind, tmp_path):
    """Generated files of each kind: exit 0, 1 or 2, no traceback, no valid-looking output
    left by a failed or killed run, in CASES distinct cases."""
    _fuzz(kind, tmp_path)


def test_fuzz_toml_writer_round_trips():
    """The suite's TOML writer gives back what it was given (for the base files and for
    generated documents), so a case's file is the perturbed document it claims to be."""
    import math
    import tomllib

    from hypothesis import strategies as st

    def same(a, b):
        if isinstance(a, float) and isinstance(b, float) and math.isnan(a):
            return math.isnan(b)
        if isinstance(a, dict):
            return (isinstance(b, dict) and set(a) == set(b)
                    and all(same(a[k], b[k]) for k in a))
        if isinstance(a, list):
            return isinstance(b, list) and len(a) == len(b) and all(map(same, a, b))
        return type(a) is type(b) and a == b

    for kind in S.KINDS:
        for base in S.bases()[kind]:
            assert same(base.doc, tomllib.loads(S.dumps(base.doc))), base.name

    @settings(max_examples=300, derandomize=True, database=None, deadline=None,
              suppress_health_check=list(HealthCheck))
    @given(st.dictionaries(st.text(max_size=6), S.toml_values, max_size=5))
    def round_trip(doc):
        assert same(doc, tomllib.loads(S.dumps(doc)))

    round_trip()


def test_fuzz_checks_catch_what_they_are_for(tmp_path):
    """The checks themselves, on made-up outcomes: an exit 3, a traceback with exit 2, a
    result left by a failed run, a killed run's file, and a result whose summary
    contradicts the exit code are each reported; a clean run and a clean failure are not."""
    base = S.bases()["scenario"][1]

    def outcome(code, stderr="", files=None, killed=False):
        fuzzer = Fuzzer("selftest", tmp_path / f"f{len(list(tmp_path.iterdir()))}")
        case = S.build_case(base, [])
        job = Job(case, fuzzer.root / "case", killed=killed)
        work = job.folder / "work"
        work.mkdir(parents=True)
        for name, content in {**case.files, **(files or {})}.items():
            (work / name).parent.mkdir(parents=True, exist_ok=True)
            (work / name).write_text(content if isinstance(content, str) else "x")
        results = [] if killed else [{"argv": case.commands[0], "code": code, "stdout": "",
                                      "stderr": stderr}]
        fuzzer._finish(job, 0, results)
        S.STATS.pop("selftest")
        return sorted(f["finding"].problem for f in fuzzer.stats["findings"].values())

    def result(valid):
        files = {"run.csv": "t\n", "summary.json": json.dumps({"valid": valid})}
        marker = {"written_by": "hugsim", "files": {
            k: hashlib.sha256(v.encode()).hexdigest() for k, v in files.items()}}
        return {f"results/x/{k}": v for k, v in files.items()} | {
            "results/x/.hugsim-result": json.dumps(marker)}

    trace = 'Traceback (most recent call last):\n  File "x.py", line 1, in f\nKeyError: 1\n'
    assert outcome(3, trace) == ["exit 3"]
    assert outcome(2, trace) == ["traceback"]
    assert outcome(2, "hugsim: error: bad", result(True)) == ["output left behind"]
    assert outcome(None, killed=True, files={"results/x/run.csv": "t"}) == [
        "output left behind"]
    assert outcome(None, killed=True, files=result(True)) == []  # killed once published
    partial = result(True) | {"results/x/run.csv": "changed"}  # not what the marker lists
    assert outcome(None, killed=True, files=partial) == ["output left behind"]
    assert outcome(0, files=result(False)) == ["summary valid flag"]
    assert outcome(1, files=result(True)) == ["summary valid flag"]
    assert outcome(0, files=result(True)) == []
    assert outcome(1, files=result(False)) == []
    assert outcome(2, "hugsim: error: bad") == []
    assert outcome(0) == ["result missing"]
