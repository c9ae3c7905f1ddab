"""Several searches on one process pool, each population sent to a worker as soon as its search proposes it.

:func:`~pytest_wpgen.engine.runner.run_requests` drives its searches in lockstep rounds and
splits every population over all workers: one search on two workers computes a population of
10 as 5 + 5 lanes (16 lanes of work at 4 lanes per vector) and leaves both workers idle while
NSGA-II selects the next population.  A pytest session knows, once collected, every search its
marked tests will ask for; :class:`SearchScheduler` runs them together on the session's
:class:`~pytest_wpgen.engine.evaluate.ProcessEvaluator`, from a thread of its own:

* **whole populations per worker** when several searches are under way (a worker computes one
  search's population while another computes the next one's, and the parent's NSGA-II work of
  one search overlaps the others' simulations); a search alone is split over the workers in
  whole vectors (:func:`~pytest_wpgen.engine.evaluate.vector_shares`);
* **the search a test waits for first, then the longest**: when a worker frees, the next
  population sent is the waited-for search's, then the others' by the work they have left (their
  remaining evaluations times their own seconds per evaluation so far), the most first, so that
  they end together rather than leave one search alone at the end, split over the workers at a
  poor scaling (three searches of 2,000 evaluations on two workers, one per vessel, waited for in
  turn: the last done at 31.6 s, against 37.7 s by submission order).  No more shares are in
  flight than there are workers, so no queue in the pool holds a waited-for population back;
* **results as they come**: each search, once its budget is spent and its front classified, is
  handed to whoever waits for it (:meth:`SearchScheduler.wait`), while the rest go on.

A search's proposals depend only on its own cases, and a case only on its waypoints and its
evaluation task, never on the batch it was simulated in: each result equals the one
:func:`~pytest_wpgen.engine.runner.run_search` gives alone with the same seed (only ``timing``
differs), whatever the order in which populations came back.

The scheduler thread never writes to the terminal: progress is kept on the ticket and shown by
the waiting thread (:meth:`SearchScheduler.wait`'s ``progress``).  An error of one search (a
vessel that breaks its contract) is raised to its waiter only; a pool that lost a worker ends
every search with :class:`~pytest_wpgen.engine.evaluate.WorkerProcessesEnded`.
"""

from __future__ import annotations

import dataclasses
import itertools
import queue
import threading
import time
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, Future
from concurrent.futures import wait as wait_for_futures
from dataclasses import dataclass, field
from typing import Any

from .evaluate import WorkerProcessesEnded, vector_shares
from .request import SearchRequest
from .result import Case, SearchResult
from .runner import SearchProgress, _Run, evaluator_facts

__all__ = ["SearchScheduler", "SearchTicket", "SchedulerClosed"]

#: Seconds between two looks of a waiting thread at its ticket (progress, a dead scheduler).
POLL_SECONDS = 0.2
#: Seconds :meth:`SearchScheduler.close` waits for its thread to end (it ends within a step of work).
CLOSE_SECONDS = 60.0


class SchedulerClosed(RuntimeError):
    """The scheduler was closed before this search finished (a test stopped by a time limit, Ctrl-C)."""


@dataclass(eq=False)
class SearchTicket:
    """One search handed to a :class:`SearchScheduler`: its request and, once done, its result or error.

    progress : the search's latest :class:`~pytest_wpgen.engine.SearchProgress` (None before its first batch).
    wall : seconds from its submission to its result.
    """

    request: SearchRequest
    order: int
    submitted: float = field(default_factory=time.perf_counter)
    progress: SearchProgress | None = None
    result: SearchResult | None = None
    error: BaseException | None = None
    wall: float | None = None
    finished: threading.Event = field(default_factory=threading.Event)

    def _end(self, result: SearchResult | None = None, error: BaseException | None = None) -> None:
        if not self.finished.is_set():
            self.result, self.error = result, error
            self.wall = time.perf_counter() - self.submitted
            self.finished.set()


@dataclass(eq=False)
class _Job:
    """A ticket's search as the scheduler thread drives it: searching, then classifying its front."""

    ticket: SearchTicket
    run: _Run
    stage: str = "search"                  # "search" -> "classify" -> done
    futures: list[Future] = field(default_factory=list)
    sent: float = 0.0
    members: list[int] = field(default_factory=list)     # the cases a "classify" share re-simulates
    classify_seconds: float = 0.0

    @property
    def waiting(self) -> bool:
        """Whether a share of this job is still with the workers."""
        return bool(self.futures)

    def work_left(self) -> float:
        """Seconds of simulation this search still needs, by its own pace so far (a search not yet
        measured counts a second per evaluation: it goes first and gets measured)."""
        recorder = self.run.recorder
        if self.stage != "search":
            return 0.0
        pace = recorder.evaluate_seconds / len(recorder.cases) if recorder.cases else 1.0
        return recorder.remaining * pace


class SearchScheduler:
    """Searches driven together on ``evaluator`` (a :class:`~pytest_wpgen.engine.evaluate.ProcessEvaluator`).

    :meth:`submit` hands a search in (validated by its
    :class:`~pytest_wpgen.engine.request.SearchRequest`, checked for pickling here, in the calling
    thread); the searches start with the first :meth:`wait` (or :meth:`start`), so that searches
    submitted together are sent together; :meth:`wait` gives a result; :meth:`close` ends what is
    under way (it does not close the evaluator, whose owner does).  ``width`` is the lanes per vector the populations
    are split by (default: this machine's vector path).
    """

    def __init__(self, evaluator: Any, width: int | None = None):
        if not (callable(getattr(evaluator, "submit", None)) and callable(getattr(evaluator, "cases", None))):
            raise ValueError(f"a SearchScheduler needs an evaluator with submit() and cases() "
                             f"(a ProcessEvaluator); got {type(evaluator).__name__}")
        if width is None:
            from ..vessels.kernel import vector_width

            width = vector_width()
        self._evaluator = evaluator
        self._width = max(1, int(width))
        self._capacity = evaluator.n_workers              # shares in flight: one per worker, none queued
        self._incoming: queue.SimpleQueue[SearchTicket] = queue.SimpleQueue()
        self._order = itertools.count()
        self._lock = threading.Lock()
        self._wanted: SearchTicket | None = None
        self._closing = threading.Event()
        self._thread: threading.Thread | None = None
        self._tickets: list[SearchTicket] = []

    # ---- the calling thread's side ------------------------------------------------------
    def submit(self, request: SearchRequest) -> SearchTicket:
        """Hand ``request``'s search in (it runs from the next :meth:`wait` or :meth:`start` on); raises
        ``ValueError`` naming the vessel's field that workers cannot get.  The request's own
        ``progress`` is not called: :meth:`wait` shows progress in the waiting thread."""
        if self._closing.is_set():
            raise SchedulerClosed("the scheduler is closed")
        from .evaluate import check_picklable

        check_picklable(request.task())
        ticket = SearchTicket(request, next(self._order))
        with self._lock:       # the tickets close() must end: those not finished, and this one
            self._tickets = [t for t in self._tickets if not t.finished.is_set()] + [ticket]
        self._incoming.put(ticket)
        return ticket

    def start(self) -> None:
        """Start driving the searches submitted (done by :meth:`wait`; a no-op once started)."""
        with self._lock:
            if self._thread is None and not self._closing.is_set():
                self._thread = threading.Thread(target=self._serve, name="wpgen-search-scheduler", daemon=True)
                self._thread.start()

    def wait(self, ticket: SearchTicket, progress: Callable[[SearchProgress], Any] | None = None) -> SearchResult:
        """``ticket``'s result, once its search is done; its searches get the workers first meanwhile.

        ``progress`` is called in this thread with each new :class:`~pytest_wpgen.engine.SearchProgress`
        (at most every :data:`POLL_SECONDS`, and with the last one).  Raises the search's error.
        """
        self._wanted = ticket
        self.start()
        shown = None
        try:
            while not ticket.finished.wait(POLL_SECONDS):
                if progress is not None and ticket.progress is not shown:
                    shown = ticket.progress
                    progress(shown)
                thread = self._thread
                if (thread is None or not thread.is_alive()) and not ticket.finished.is_set():
                    raise RuntimeError("internal error: the search scheduler ended without finishing a search")
        finally:
            if self._wanted is ticket:
                self._wanted = None
        if progress is not None and ticket.progress is not None and ticket.progress is not shown:
            progress(ticket.progress)
        if ticket.error is not None:
            raise ticket.error
        return ticket.result

    def close(self, timeout: float = CLOSE_SECONDS) -> None:
        """Stop driving: searches not done end with :class:`SchedulerClosed`; shares still with the
        workers are cancelled or left to the evaluator's owner, who closes it next.

        Returns once the scheduler's thread has ended: it looks at the stop every
        :data:`POLL_SECONDS` between short steps of work, so on a loaded machine too; a
        thread that still runs after ``timeout`` s is said so (``RuntimeWarning``), not left
        behind unnoticed (it would go on importing and computing after the session).
        """
        self._closing.set()
        thread = self._thread
        if thread is not None and thread is not threading.current_thread():
            thread.join(timeout)
            if thread.is_alive():
                import warnings

                warnings.warn(f"pytest-wpgen: the search scheduler's thread did not end within {timeout:g} s "
                              f"of being closed", RuntimeWarning, stacklevel=2)
        for ticket in list(self._tickets):
            ticket._end(error=SchedulerClosed("the search was stopped before it finished (the scheduler closed)"))

    def __enter__(self) -> "SearchScheduler":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    # ---- the scheduler thread ---------------------------------------------------------------
    def _serve(self) -> None:
        jobs: list[_Job] = []
        try:
            while not self._closing.is_set():
                self._take_incoming(jobs, block=not jobs)
                self._send(jobs)
                in_flight = [f for job in jobs for f in job.futures]
                if in_flight:
                    wait_for_futures(in_flight, timeout=POLL_SECONDS, return_when=FIRST_COMPLETED)
                for job in [j for j in jobs if j.futures and all(f.done() for f in j.futures)]:
                    self._receive(job)
                jobs = [job for job in jobs if not job.ticket.finished.is_set()]
        except WorkerProcessesEnded as exc:
            for job in jobs:
                job.ticket._end(error=exc)
        except BaseException as exc:  # noqa: BLE001 - every waiter must hear of it, never hang
            for job in jobs:
                job.ticket._end(error=exc)
            raise
        finally:
            for job in jobs:
                for future in job.futures:
                    future.cancel()
                job.ticket._end(error=SchedulerClosed("the search was stopped before it finished"))

    def _take_incoming(self, jobs: list[_Job], block: bool) -> None:
        try:
            ticket = self._incoming.get(timeout=POLL_SECONDS) if block else self._incoming.get_nowait()
        except queue.Empty:
            return
        while True:
            self._start(ticket, jobs)
            try:
                ticket = self._incoming.get_nowait()
            except queue.Empty:
                return

    @staticmethod
    def _start(ticket: SearchTicket, jobs: list[_Job]) -> None:
        def keep(progress: SearchProgress) -> None:      # shown by the waiting thread, not this one
            ticket.progress = progress

        try:
            run = _Run(ticket.request.with_progress(keep), time.perf_counter())
        except Exception as exc:  # noqa: BLE001 - the request's own error, to its waiter
            ticket._end(error=exc)
            return
        jobs.append(_Job(ticket, run))

    def _send(self, jobs: list[_Job]) -> None:
        """Fill the free places in flight with the populations (or classifications) of the jobs that
        have none out, the waited-for search first, then in submission order."""
        wanted = self._wanted
        ready = sorted((job for job in jobs if not job.waiting),
                       key=lambda j: (j.ticket is not wanted, -j.work_left(), j.ticket.order))
        unfinished = len(jobs)
        for job in ready:
            free = self._capacity - sum(len(j.futures) for j in jobs)
            if free <= 0:
                return
            parts = min(free, max(1, self._evaluator.n_workers // unfinished))
            try:
                self._send_job(job, parts)
            except WorkerProcessesEnded:
                raise
            except Exception as exc:  # noqa: BLE001 - this search's failure (its proposer, its task), to its waiter
                job.ticket._end(error=exc)

    def _send_job(self, job: _Job, parts: int) -> None:
        run = job.run
        if job.stage == "search" and run.done:
            job.stage = "classify"
            job.members = run.unclassified_members()
        if job.stage == "search":
            points = run.propose()
            task = run.task
        else:
            if not job.members:
                self._finish(job)
                return
            points = [run.recorder.cases[i].waypoints.array for i in job.members]
            task = dataclasses.replace(run.task, classify=True)
        job.sent = time.perf_counter()
        job.futures = [self._evaluator.submit(task, points[share])
                       for share in vector_shares(len(points), parts, self._width)]

    def _receive(self, job: _Job) -> None:
        futures, job.futures = job.futures, []
        try:
            cases: list[Case] = [case for future in futures for case in self._evaluator.cases(future)]
            seconds = time.perf_counter() - job.sent
            if job.stage == "search":
                job.run.tell(cases, seconds)
            else:
                job.classify_seconds += seconds
                job.run.recorder.classified(job.members, cases)
                self._finish(job)
        except WorkerProcessesEnded:
            raise
        except Exception as exc:  # noqa: BLE001 - a vessel that broke its contract: this search's error
            job.ticket._end(error=exc)

    def _finish(self, job: _Job) -> None:
        run, ticket = job.run, job.ticket
        timing = run.timing(time.perf_counter() - ticket.submitted, job.classify_seconds,
                            evaluator_facts(self._evaluator), 1)
        ticket._end(result=run.result({**timing, "scheduled": True}))
