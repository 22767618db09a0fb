"""Worker processes for the core's batch work: a long script's keys and life made on every core (issue 9.11).

Why not multiprocessing: its spawn start re-imports the caller's ``__main__`` in every child, and a pipeline
script without an ``if __name__ == "__main__"`` guard (or Blender's own main) must never run twice. Here each
worker is ``sys.executable -c BOOT``: it makes the add-on's package importable without running its
``__init__`` (which imports bpy), then answers jobs read from its stdin — (job id, "module:function", args)
pickled with a length prefix — with (job id, ok, result or message). Only the core's pure functions are called
there, so a job gives exactly what it gives in-process (same input, same output); the order of results is the
order of the jobs, whatever worker ran them.

``Pool.start(n)`` returns None when workers cannot be had (one core, ``LAFAL_WORKERS=0``, an interpreter that
does not start or answer): callers then do the work themselves.
"""
from __future__ import annotations

import os
import pickle
import queue
import struct
import subprocess
import sys
import threading

PACKAGE = __name__.rsplit(".", 2)[0]                 # "addon", or bl_ext.user_default.lafal in Blender
PACKAGE_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

BOOT = (
    "import sys, types\n"
    "name, path = sys.argv[1], sys.argv[2]\n"
    "parts = name.split('.')\n"
    "for i in range(1, len(parts) + 1):\n"
    "    m = types.ModuleType('.'.join(parts[:i]))\n"
    "    m.__path__ = [path] if i == len(parts) else []\n"
    "    sys.modules.setdefault(m.__name__, m)\n"
    "sys.modules[name].__path__ = [path]\n"
    "import importlib\n"
    "importlib.import_module(name + '.core.workers').serve()\n"
)


def _send(stream, obj) -> None:
    data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
    stream.write(struct.pack("<Q", len(data)))
    stream.write(data)
    stream.flush()


def _recv(stream):
    head = stream.read(8)
    if len(head) < 8:
        raise EOFError("the worker stopped")
    (n,) = struct.unpack("<Q", head)
    data = stream.read(n)
    if len(data) < n:
        raise EOFError("the worker stopped")
    return pickle.loads(data)


def serve() -> None:
    """The worker's loop (run by BOOT): one job at a time until stdin closes."""
    import gc
    import importlib
    out, inp = sys.stdout.buffer, sys.stdin.buffer
    sys.stdout = sys.stderr          # a stray print must not break the protocol
    # the cyclic collector re-walked every analysis a worker keeps between its jobs (blender/jobs.py); nothing
    # here makes cycles but an error's traceback, so it runs once every COLLECT_EVERY jobs
    gc.disable()
    done = 0
    while True:
        done += 1
        if done % COLLECT_EVERY == 0:
            gc.collect()
        try:
            job_id, target, args, kwargs = _recv(inp)
        except EOFError:
            return
        try:
            mod, fn = target.split(":")
            result = getattr(importlib.import_module(f"{PACKAGE}.{mod}"), fn)(*args, **kwargs)
            _send(out, (job_id, True, result))
        except Exception as exc:   # sent back as one sentence; the caller raises it
            _send(out, (job_id, False, f"{type(exc).__name__}: {exc}"))


COLLECT_EVERY = 64   # jobs between a worker's collections
CLOSE_S = 0.5        # seconds a worker has to end when its pool closes


def wanted(default: int | None = None) -> int:
    """How many workers: LAFAL_WORKERS (0 = none), else the machine's cores (at most 4)."""
    env = os.environ.get("LAFAL_WORKERS", "")
    if env.strip().isdigit():
        return int(env)
    n = default if default is not None else min(os.cpu_count() or 1, 4)
    return n if n > 1 else 0


class Pool:
    """n worker processes; ``submit`` queues a job, ``result`` waits for it (jobs run in any order).

    Each worker has its own queue: ``submit(..., after=job)`` sends a job to the worker that ran (or will run)
    ``job``, which may have kept state for it (blender/jobs.py keeps a chunk's analyses between its two jobs);
    other jobs go to the worker with the fewest queued. ``urgent`` jobs are taken before the others queued
    (each kind in the order sent)."""

    def __init__(self, procs):
        self.procs = procs
        self.queues = [queue.PriorityQueue() for _ in procs]
        self.queued = [0] * len(procs)
        self.worker_of: dict[int, int] = {}
        self.done: dict[int, tuple] = {}
        self.cond = threading.Condition()
        self.next_id = 0
        self.broken: str | None = None
        self.threads = [threading.Thread(target=self._drive, args=(p, k), daemon=True) for k, p in enumerate(procs)]
        for t in self.threads:
            t.start()

    @classmethod
    def start(cls, n: int | None = None):
        n = wanted() if n is None else n
        exe = sys.executable or ""
        # an interpreter that is not Python (a Blender built against the system's Python can report its own
        # binary, which would open a window): no workers
        if n <= 0 or not exe or os.path.basename(exe).lower().startswith("blender"):
            return None
        procs = []
        try:
            for _ in range(n):
                procs.append(subprocess.Popen([exe, "-c", BOOT, PACKAGE, PACKAGE_DIR],
                                              stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                              stderr=subprocess.DEVNULL))
            for p in procs:   # each answers a ping before it gets work: a broken interpreter is found now
                _send(p.stdin, (-1, "core.workers:ping", (), {}))
                if _answer_within(p, PING_S)[:2] != (-1, True):
                    raise OSError("no answer")
        except (OSError, EOFError, pickle.PickleError, ValueError):
            for p in procs:
                _kill(p)
            return None
        return cls(procs)

    def _drive(self, proc, k: int) -> None:
        while True:
            _, _, item = self.queues[k].get()
            if item is None:
                return
            job_id = item[0]
            try:
                _send(proc.stdin, item)
                got = _recv(proc.stdout)
            except (OSError, EOFError, pickle.PickleError, ValueError) as exc:
                got = (job_id, False, f"the worker stopped ({exc})")
            with self.cond:
                self.done[job_id] = got[1:]
                self.queued[k] -= 1
                self.cond.notify_all()

    def submit(self, target: str, *args, after: int | None = None, urgent: bool = False, **kwargs) -> int:
        """Queue ``target`` ("module:function" under the package, e.g. "core.coart:finish_many")."""
        with self.cond:
            job_id = self.next_id
            self.next_id += 1
            k = self.worker_of[after] if after is not None else min(range(len(self.queued)),
                                                                    key=self.queued.__getitem__)
            self.worker_of[job_id] = k
            self.queued[k] += 1
        self.queues[k].put((0 if urgent else 1, job_id, (job_id, target, args, kwargs)))
        return job_id

    def ready(self, job_id: int) -> bool:
        """Whether ``result(job_id)`` would answer at once."""
        with self.cond:
            return job_id in self.done

    def result(self, job_id: int):
        with self.cond:
            while job_id not in self.done:
                self.cond.wait()
            ok, value = self.done.pop(job_id)
        if not ok:
            raise WorkerError(value)
        return value

    def close(self) -> None:
        """Stop the workers: idle ones end at once; one still busy with a job nobody waits for any more (Esc
        during a long run) is killed after CLOSE_S, so closing never waits for it."""
        for q in self.queues:
            q.put((-1, -1, None))
        for p in self.procs:
            _kill(p, CLOSE_S)
        for t in self.threads:
            t.join(timeout=CLOSE_S)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


PING_S = 20.0   # seconds a new worker has to answer (it imports nothing heavy before the first job)


def _answer_within(proc, seconds: float):
    """The worker's first answer, or OSError when none comes in time (an interpreter that hangs)."""
    box = []

    def read():
        try:
            box.append(_recv(proc.stdout))
        except (OSError, EOFError, pickle.PickleError, ValueError) as exc:
            box.append(exc)
    t = threading.Thread(target=read, daemon=True)
    t.start()
    t.join(seconds)
    if not box or isinstance(box[0], Exception):
        raise OSError("no answer in time")
    return box[0]


class WorkerError(RuntimeError):
    """A job failed in a worker (its message is the worker's)."""


def ping() -> bool:
    return True


def pid() -> int:
    """Which worker ran a job (tests)."""
    return os.getpid()


def loaded(name: str) -> bool:
    """Whether the worker has imported module ``name`` (tests: a worker never imports bpy, which Blender's own
    Python cannot import outside Blender)."""
    return name in sys.modules


def _kill(p, wait: float = 2.0) -> None:
    try:
        if p.stdin:
            p.stdin.close()
        p.wait(timeout=wait)
    except (OSError, subprocess.TimeoutExpired):
        p.kill()
        try:
            p.wait(timeout=wait)
        except subprocess.TimeoutExpired:
            pass
