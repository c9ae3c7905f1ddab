"""The ``wpgen`` command: simulate a vessel's plan, run a search, or run the paper's evaluation.

::

    wpgen simulate mariner --plot mariner.png
    wpgen search mariner --strategy comb --budget 1000 --seed 1 --out runs/m1
    wpgen experiment --vessels mariner,remus100 --runs 10 --budget 1000 --out campaign/
    wpgen report campaign/
    wpgen verify campaign/

``search`` writes ``<out>/result.json`` (all cases, settings and seeds; read it
back with ``SearchResult.load``) and ``<out>/search.png``, and shows a progress
bar on stderr (plain lines when stderr is not a terminal).  Bad arguments exit
with status 2 and a one-line message.  ``experiment``, ``report`` and ``verify`` come with the
``wpgen-experiments`` distribution (``pip install -e ./experiments`` in this repository): an installed
package adds subcommands to ``wpgen`` with an entry point of the group ``pytest_wpgen.commands``
(:data:`COMMANDS_GROUP`), a function that takes argparse's ``subparsers`` and registers its commands,
each setting ``handler(args, stdout, stderr) -> exit status``.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections import Counter
from collections.abc import Sequence
from pathlib import Path
from typing import TextIO

import numpy as np

from .arguments import Parser, workers

__all__ = ["main", "build_parser", "ProgressBar"]


class ProgressBar:
    """A ``run_search`` progress callback writing to a stream.

    On a terminal it redraws one line; otherwise it writes a plain line at
    every 10 % of the budget (and at the end).  The time left is extrapolated from the
    batches after the first one: the first may include compiling the simulator (once per
    machine) or starting worker processes, which later batches do not pay again.
    """

    def __init__(self, stream: TextIO, width: int = 30):
        self.stream = stream
        self.width = width
        self.tty = bool(getattr(stream, "isatty", lambda: False)())
        self._next_report = 0.0
        self._first: tuple[int, float] | None = None     # (evaluations, elapsed s) at the first report

    def seconds_left(self, n_evaluations: int, budget: int, elapsed: float) -> float | None:
        """The time left at the rate since the first report (None before a second one)."""
        if self._first is None:
            self._first = (n_evaluations, elapsed)
            return None
        n0, t0 = self._first
        if n_evaluations <= n0:
            return None
        return (elapsed - t0) / (n_evaluations - n0) * max(budget - n_evaluations, 0)

    def __call__(self, p) -> None:
        done = p.n_evaluations / p.budget
        left = self.seconds_left(p.n_evaluations, p.budget, p.elapsed)
        eta = f"~{left:.0f} s left" if left is not None else "time left known after the next batch"
        missed = getattr(p, "best_missed_waypoint", None)
        best = f"best unstable {p.best_unstable:.4f}" + (f" (missed WP {missed})" if missed else "")
        text = (f"{p.n_evaluations}/{p.budget} evaluations, front {p.front_size}, "
                f"{best}, {p.n_diverged} diverged, "
                f"{p.elapsed:.0f} s elapsed, {eta}")
        if self.tty:
            filled = int(round(self.width * done))
            self.stream.write(f"\r[{'#' * filled}{'.' * (self.width - filled)}] {text}\033[K")
            if p.n_evaluations >= p.budget:
                self.stream.write("\n")
            self.stream.flush()
        elif done >= self._next_report or p.n_evaluations >= p.budget:
            self.stream.write(text + "\n")
            self.stream.flush()
            self._next_report = np.floor(done * 10.0 + 1e-9) / 10.0 + 0.1


#: The entry-point group of packages that add subcommands to ``wpgen``.
COMMANDS_GROUP = "pytest_wpgen.commands"

#: Subcommands that the paper's evaluation adds, for a hint when it is not installed.
EXPERIMENT_COMMANDS = ("experiment", "report", "verify")


class _Parser(Parser):
    """``wpgen``'s parser: says where the paper's evaluation commands come from when they are missing."""

    def error(self, message: str):
        if "invalid choice" in message and any(repr(c) in message for c in EXPERIMENT_COMMANDS):
            message += ("; the paper's evaluation commands come with wpgen-experiments "
                        "(pip install -e ./experiments in the pytest-wpgen repository)")
        super().error(message)


def _added_subcommands(subparsers) -> None:
    """Let every installed package of :data:`COMMANDS_GROUP` register its subcommands."""
    from importlib.metadata import entry_points

    for entry in sorted(entry_points(group=COMMANDS_GROUP), key=lambda e: e.name):
        entry.load()(subparsers)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``wpgen``."""
    from .engine import approaches
    from . import profiles, vessels

    parser = _Parser(prog="wpgen", description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    sim = sub.add_parser("simulate", help="simulate a vessel over its MSS plan and summarise the run")
    sim.add_argument("vessel", choices=vessels.names())
    sim.add_argument("--plot", metavar="PNG", help="write a picture of the plan and the path")
    sim.add_argument("--waypoints", metavar="JSON",
                     help="simulate these waypoints instead (a file written by Waypoints.to_json, or a list)")

    search = sub.add_parser("search", help="run WPgen (or random search) and save the result")
    search.add_argument("vessel", choices=vessels.names())
    search.add_argument("--strategy", default=approaches.DEFAULT, choices=approaches.names(),
                        help=f"seeding of NSGA-II, or 'random' for random search (default: {approaches.DEFAULT})")
    search.add_argument("--budget", type=int, default=1000, help="number of simulations (default: 1000)")
    search.add_argument("--pop-size", type=int, default=approaches.POP_SIZE,
                        help=f"population size (default: {approaches.POP_SIZE}, as in the paper)")
    search.add_argument("--seed", type=int, default=0, help="random seed (default: 0)")
    search.add_argument("--workers", type=workers, default=1,
                        help="1 (serial; default), a number of processes, 'auto' (one per core), or a Dask "
                             "scheduler address")
    search.add_argument("--out", required=True, metavar="DIR", help="directory for result.json and search.png")
    search.add_argument("--profile", default=profiles.DEFAULT, choices=profiles.names(),
                        help=f"the reading of the method (default: {profiles.DEFAULT}; see pytest_wpgen.profiles)")
    search.add_argument("--no-plot", action="store_true", help="skip the PNG")
    search.add_argument("--quiet", action="store_true", help="no progress output")

    _added_subcommands(sub)   # experiment, report, verify (wpgen-experiments), when installed
    return parser


def _simulate(args: argparse.Namespace, out: TextIO) -> int:
    from . import Waypoints, vessels
    from .engine.classify import classify_trajectory

    vessel = vessels.get(args.vessel)
    plan = vessel.default_waypoints
    source = "the MSS plan" if isinstance(vessel, vessels.Vessel) else "its default plan"
    if args.waypoints:
        path = Path(args.waypoints)
        text = path.read_text(encoding="utf-8") if path.exists() else args.waypoints
        plan = Waypoints.from_json(text)
        source = f"the waypoints in {args.waypoints}" if path.exists() else "the given waypoints"
    t0 = time.perf_counter()
    vessel.simulate(plan, t_final=2 * vessel.h)            # loads (or compiles) the compiled code
    t1 = time.perf_counter()
    traj = vessel.simulate(plan)
    t2 = time.perf_counter()
    classes = Counter(classify_trajectory(traj))
    switches = ", ".join(f"{t:.1f}" for t in traj.switch_times) or "none"
    y_e = float(np.max(np.abs(traj.cross_track))) if traj.cross_track.size else 0.0
    out.write(
        f"{vessel.name}: simulated {traj.duration:.1f} s of "
        f"{'its own stop time' if vessel.t_final is None else f'{vessel.t_final:.0f} s'} ({traj.t.size} samples at "
        f"h = {vessel.h} s) over {source} of {plan.n} waypoints; switched waypoint {len(traj.switch_times)} "
        f"times (at {switches} s); reached all waypoints: {'yes' if traj.reached_all else 'no'}; "
        f"diverged: {'yes' if traj.diverged else 'no'}; max |y_e| = {y_e:.1f} m; legs: "
        + ", ".join(f"{n} {c}" for c, n in sorted(classes.items()))
        + f"; wall time {t2 - t1:.3f} s (+{t1 - t0:.2f} s loading compiled code).\n"
    )
    if args.plot:
        from .evidence.plotting import plot_simulation

        written = plot_simulation(traj, args.plot, r_switch=vessel.r_switch)
        out.write(f"wrote {written}\n")
    return 0


def _search(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    from . import vessels
    from .engine import SearchRequest, run_requests
    from .files import check_writable_folder

    out_dir = check_writable_folder(args.out)          # before the search, not after it
    # the one request of the search: its vessel is the profile's (the paper's depth range may pass the
    # Remus 100's 100 m rating), so that the picture can re-simulate any case the search found; a bad
    # count is one line, before the compile notice
    request = SearchRequest.resolve(args.vessel, args.strategy, args.budget, args.pop_size, args.seed,
                                    None if args.quiet else ProgressBar(err), profile=args.profile)
    vessel = request.vessel
    batches = [(request.pop_size, "lean")] + ([] if args.no_plot else [(1, "full")])    # the picture re-simulates
    notice = None if args.quiet else vessels.compile_notice(vessel, *batches)
    if notice:
        err.write(f"wpgen: {notice}\n")
        err.flush()
    (res,) = run_requests([request], workers=args.workers)
    written = [res.save(out_dir / "result.json")]
    if not args.no_plot:
        from .evidence.plotting import plot_search

        written.append(plot_search(res, vessel, out_dir / "search.png"))
    # printed once every file is written: a reader that stops reading (| head) loses no file
    front = res.front_of()                  # the profile's front (PlatEMO's final population by default)
    from .evidence.plotting import search_findings

    types = Counter(c.leg_classes for c in front)
    common = ", ".join(f"{'/'.join(t)} x{n}" for t, n in types.most_common(3))
    out.write(
        f"{res.vessel} {res.strategy}: {res.n_evaluations} evaluations in {res.timing['wall']:.1f} s "
        f"({res.timing['search']:.1f} s outside simulation), {sum(c.diverged for c in res.cases)} diverged; "
        f"{res.settings['profile']['front']} front of {len(front)}, best unstable "
        f"{max((c.unstable for c in front), default=float('nan')):.4f}; front path types: {common or 'none'}; "
        f"{search_findings(front)}; profile {args.profile}\n"
    )
    for path in written:
        out.write(f"wrote {path}\n")
    return 0


def main(argv: Sequence[str] | None = None, stdout: TextIO | None = None, stderr: TextIO | None = None) -> int:
    """Run ``wpgen``; returns the exit status (0 success, 2 bad input, 130 interrupted)."""
    out = sys.stdout if stdout is None else stdout
    err = sys.stderr if stderr is None else stderr
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:               # argparse already printed its message
        return int(exc.code or 0)
    try:
        if args.command == "simulate":
            return _simulate(args, out)
        if args.command == "search":
            return _search(args, out, err)
        return args.handler(args, out, err)
    except BrokenPipeError as exc:
        if _reader_gone(out):               # the reader of stdout went away (| head): not an error of ours
            _silence(out)
            return 141
        # another pipe broke (a worker process that died): an error, said as such
        err.write(f"wpgen {args.command}: error: a pipe to another process broke ({exc}); "
                  f"a worker process ended unexpectedly? --workers 1 runs in this process\n")
        return 1
    except (ValueError, OSError, ImportError) as exc:
        message = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        err.write(f"wpgen {args.command}: error: {message}\n")
        return 2
    except KeyboardInterrupt:
        err.write("wpgen: interrupted\n")
        return 130


def _reader_gone(stream: TextIO) -> bool:
    """Whether writing to ``stream`` fails because its reader went away (a closed pipe)."""
    try:
        stream.flush()
    except BrokenPipeError:
        return True
    except (OSError, ValueError):
        return False
    return False


def _silence(stream: TextIO) -> None:
    """Point a closed pipe's file descriptor at /dev/null, so that the interpreter's final flush
    does not fail again on it."""
    try:
        descriptor = stream.fileno()
    except (AttributeError, OSError, ValueError):
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, descriptor)
    os.close(devnull)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
