"""The ``experiment``, ``report`` and ``verify`` subcommands of ``wpgen`` (also ``python -m wpgen_experiments``).

::

    wpgen experiment --vessels mariner,remus100,npsauv --approaches seed,comb,rnd,random \\
                     --runs 30 --budget 10000 --out campaign/          [--scheduler tcp://host:8786]
                     [--profile paper[,authors-code]] [--result-form compact|full] [--share K]
    wpgen report campaign/ [--out campaign/report] [--profile NAME]
    wpgen report campaign/ other-campaign/ ... --out DIR
    wpgen verify campaign/ [--workers K] [--this-path]

``experiment`` runs (or resumes: run the same command again) a campaign and
shows a progress bar with ETA on stderr; ``report`` rebuilds the tables and
plots from the result files alone (given several campaigns, one report with a
reading per profile, :mod:`~wpgen_experiments.combined`); ``verify`` simulates every stored front
member again and says whether the files agree with this engine (exit 1 when
one does not).  Bad arguments exit with status 2 and a one-line message; an
interrupted campaign exits with 130.

Wiring into another parser::

    sub = parser.add_subparsers(dest="command")
    add_subcommands(sub)
    args = parser.parse_args()
    sys.exit(args.handler(args))
"""

from __future__ import annotations

import argparse
import signal
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any, TextIO

from pytest_wpgen.arguments import Parser, integer_at_least, name_list, workers
from pytest_wpgen import profiles
from pytest_wpgen.engine import approaches

__all__ = ["add_subcommands", "experiment_command", "report_command", "verify_command", "build_parser", "main"]

DEFAULT_APPROACHES = ",".join(approaches.names())


# ---- argument types: pytest_wpgen.arguments (one line, status 2), and the names known here ------
def _profile_names() -> tuple[str, ...]:
    return profiles.names()


def _vessel_names() -> tuple[str, ...]:
    from pytest_wpgen import vessels

    return vessels.names()


def _strategy_names() -> tuple[str, ...]:
    return approaches.names()


def _scheduler(text: str) -> str:
    if ":" not in text:
        raise argparse.ArgumentTypeError(f"expected a scheduler address like tcp://host:8786, got {text!r}")
    return text


def _alpha(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number in (0, 1), got {text!r}") from None
    if not 0.0 < value < 1.0:
        raise argparse.ArgumentTypeError(f"expected a number in (0, 1), got {value}")
    return value


# ---- registration --------------------------------------------------------------------------------
def add_subcommands(subparsers: Any) -> None:
    """Register ``experiment``, ``report`` and ``verify`` on an argparse ``subparsers`` object.

    Each sets ``args.handler``: call ``args.handler(args)`` for the exit status.
    """
    exp = subparsers.add_parser(
        "experiment", help="run (or resume) an evaluation campaign: vessels x approaches x runs",
        description="Run every (vessel, approach, run) search not yet in --out; rerun the same command "
                    "to resume an interrupted campaign.")
    exp.add_argument("--vessels", type=name_list("vessel", _vessel_names), default=None,
                     help="comma-separated vessels (default: every registered vessel)")
    exp.add_argument("--approaches", type=name_list("approach", _strategy_names), default=DEFAULT_APPROACHES,
                     help=f"comma-separated approaches (default: {DEFAULT_APPROACHES})")
    exp.add_argument("--runs", type=integer_at_least("runs", 1), default=30, help="runs per vessel and approach (default: 30)")
    exp.add_argument("--budget", type=integer_at_least("budget", 1), default=10_000,
                     help="simulations per run (default: 10000, as in the paper)")
    exp.add_argument("--pop-size", type=integer_at_least("pop_size", 2), default=approaches.POP_SIZE,
                     help=f"population size (default: {approaches.POP_SIZE}, as in the paper)")
    exp.add_argument("--seed", type=integer_at_least("seed", 0), default=0,
                     help="base seed; task seeds derive from it, the vessel, the approach and the run (default: 0)")
    exp.add_argument("--out", required=True, metavar="DIR", help="campaign folder (created; reused to resume)")
    exp.add_argument("--workers", type=workers, default="auto",
                     help="local processes running tasks in parallel, 'auto' (one per core; default), or a Dask "
                          "scheduler address (the same as --scheduler)")
    exp.add_argument("--scheduler", type=_scheduler, default=None, metavar="ADDRESS",
                     help="run the tasks on this dask.distributed scheduler (tcp://host:8786) instead")
    exp.add_argument("--profile", type=name_list("profile", _profile_names), default=(profiles.DEFAULT,),
                     metavar="NAME[,NAME]",
                     help=f"the profile(s) every search runs under, comma-separated: {', '.join(profiles.names())} "
                          f"(default: {profiles.DEFAULT})")
    exp.add_argument("--result-form", choices=("compact", "full"), default="compact",
                     help="compact result files (the fronts, their classes under every profile, the convergence; "
                          "small enough to commit; default) or full ones (every case)")
    exp.add_argument("--share", type=integer_at_least("share", 1), default=1, metavar="K",
                     help="run up to K searches of one vessel together in each process, their populations "
                          "simulated as one batch (fuller vectors; the same results; an interrupt loses the "
                          "groups running; default: 1)")
    exp.add_argument("--quiet", action="store_true", help="no progress output")
    exp.set_defaults(handler=experiment_command)

    rep = subparsers.add_parser(
        "report", help="tables (Markdown, CSV) and plots (PNG) of a campaign folder, or of several side by side",
        description="Rebuild the RQ1-RQ3 tables and the plots from the result files of a campaign folder. "
                    "Given several, write one report (--out) in which each run is read as the registered profile "
                    "whose definition its file records, the readings side by side with the paper's figures.")
    rep.add_argument("folder", metavar="CAMPAIGN", nargs="+",
                     help="campaign folder (with runs/ and manifest.json); several: one report over all of them")
    rep.add_argument("--out", metavar="DIR", default=None,
                     help="output folder (default: CAMPAIGN/report; required with several campaigns)")
    rep.add_argument("--alpha", type=_alpha, default=0.05, help="significance level (default: 0.05)")
    rep.add_argument("--no-plots", action="store_true", help="tables only (plots re-simulate cases)")
    rep.add_argument("--profile", choices=_profile_names(), default=None,
                     help="the runs to report on first when the campaign has several profiles "
                          "(default: the paper's when present; one campaign only)")
    rep.set_defaults(handler=report_command)

    ver = subparsers.add_parser(
        "verify", help="simulate a campaign's stored front members again: do its files hold on this engine?",
        description="Simulate every front member stored in a campaign's compact result files again and compare "
                    "the leg counts, objectives and classes with the stored ones (exit 1 when any differ).")
    ver.add_argument("folder", metavar="CAMPAIGN", help="campaign folder (with runs/)")
    ver.add_argument("--workers", type=integer_at_least("workers", 1), default=1,
                     help="processes checking files side by side (default: 1)")
    ver.add_argument("--quiet", action="store_true", help="print the summary line and the problems only")
    ver.add_argument("--this-path", action="store_true",
                     help="check every file on this machine's vector path, not on the one it was made on "
                          "(results are reproducible bit for bit on their own path only)")
    ver.set_defaults(handler=verify_command)


# ---- handlers ------------------------------------------------------------------------------------
def _one_line(exc: BaseException) -> str:
    text = str(exc).splitlines()[0] if str(exc) else ""
    return text or type(exc).__name__


class _TerminateAsInterrupt:
    """Within the block, SIGTERM (``kill``) stops the campaign like Ctrl-C does (main thread only)."""

    def __enter__(self):
        self.previous = None
        try:
            self.previous = signal.signal(signal.SIGTERM, self._raise)
        except ValueError:                   # not the main thread: leave signals alone
            pass
        return self

    @staticmethod
    def _raise(signum, frame):
        raise KeyboardInterrupt

    def __exit__(self, *exc):
        if self.previous is not None:
            signal.signal(signal.SIGTERM, self.previous)
        return False


def experiment_command(args: argparse.Namespace, stdout: TextIO | None = None, stderr: TextIO | None = None) -> int:
    """Run the campaign of ``args``; 0 when complete, 1 when tasks failed, 2 bad input, 130 interrupted."""
    from .campaign import CampaignSpec, make_backend, run_campaign
    from .progress import CampaignProgressBar

    out = sys.stdout if stdout is None else stdout
    err = sys.stderr if stderr is None else stderr
    try:
        spec = CampaignSpec(vessels=tuple(args.vessels or _vessel_names()), approaches=tuple(args.approaches),
                            runs=args.runs, budget=args.budget, pop_size=args.pop_size, seed=args.seed,
                            profiles=tuple(args.profile), result_form=args.result_form)
        scheduler = args.scheduler
        if isinstance(args.workers, str) and args.workers != "auto":      # a scheduler address
            if scheduler is not None and scheduler != args.workers:
                raise ValueError(f"--workers {args.workers} and --scheduler {scheduler} name two clusters")
            scheduler = args.workers
        backend = make_backend(workers=1 if scheduler else args.workers, scheduler=scheduler)
        progress = None if args.quiet else CampaignProgressBar(err)
        command = ["wpgen", "experiment", "--vessels", ",".join(spec.vessels), "--approaches",
                   ",".join(spec.approaches), "--runs", str(spec.runs), "--budget", str(spec.budget),
                   "--pop-size", str(spec.pop_size), "--seed", str(spec.seed), "--profile",
                   ",".join(spec.profiles), "--result-form", spec.result_form, "--share", str(args.share),
                   "--out", str(args.out)]
        if scheduler:
            command += ["--scheduler", scheduler]
        with _TerminateAsInterrupt():
            outcome = run_campaign(spec, args.out, backend=backend, progress=progress, command=command,
                                   share=args.share)
    except (ValueError, OSError, ImportError) as exc:
        err.write(f"wpgen experiment: error: {_one_line(exc)}\n")
        return 2
    except KeyboardInterrupt:                      # before the campaign loop took over
        err.write("wpgen experiment: interrupted; run the same command again to resume\n")
        return 130
    total = len(spec.tasks())
    for key, why in outcome.replaced.items():
        err.write(f"wpgen experiment: {key}: the existing file was not a valid result ({why}); "
                  f"kept as .bad and re-ran\n")
    for key, error in outcome.failed.items():
        err.write(f"wpgen experiment: {key} failed: {error}\n")
    done = len(outcome.skipped) + len(outcome.ran)
    out.write(f"campaign {args.out}: {done}/{total} tasks done ({len(outcome.ran)} run now in "
              f"{outcome.wall:.0f} s, {len(outcome.skipped)} already done, {len(outcome.failed)} failed)\n")
    if outcome.interrupted:
        err.write("wpgen experiment: interrupted; finished runs are saved, run the same command again to resume\n")
        return 130
    if outcome.failed:
        return 1
    out.write(f"next: wpgen report {args.out}\n")
    return 0


def _campaign_folder(path: str, command: str, err: TextIO) -> Path | None:
    """``path`` as a folder, or None after a one-line error on ``err``."""
    folder = Path(path)
    if folder.is_dir():
        return folder
    err.write(f"wpgen {command}: error: {folder} is not a folder\n")
    return None


def report_command(args: argparse.Namespace, stdout: TextIO | None = None, stderr: TextIO | None = None) -> int:
    """Write the report of ``args.folder`` (one folder or several); 0 on success, 2 when nothing usable was
    found or the folders cannot be reported on together."""
    from .report import write_report

    out = sys.stdout if stdout is None else stdout
    err = sys.stderr if stderr is None else stderr
    given = [args.folder] if isinstance(args.folder, str) else list(args.folder)
    folders = [_campaign_folder(path, "report", err) for path in given]
    if any(folder is None for folder in folders):
        return 2
    if len(folders) > 1:
        if args.out is None:
            err.write("wpgen report: error: several campaigns need --out DIR (there is no one campaign's report/)\n")
            return 2
        if getattr(args, "profile", None) is not None:
            err.write("wpgen report: error: --profile chooses the primary runs of one campaign; a report on several "
                      "shows every reading\n")
            return 2
    try:
        if len(folders) > 1:
            from .combined import write_combined_report

            summary = write_combined_report(folders, args.out, alpha=args.alpha, plots=not args.no_plots)
        else:
            summary = write_report(folders[0], args.out, alpha=args.alpha, plots=not args.no_plots,
                                   profile=getattr(args, "profile", None))
    except (ValueError, OSError, ImportError) as exc:
        err.write(f"wpgen report: error: {_one_line(exc)}\n")
        return 2
    for s in summary.skipped:
        err.write(f"wpgen report: skipped {s.file}: {s.reason}\n")
    for note in summary.notes:
        err.write(f"wpgen report: note: {note}\n")
    out.write(summary.headline() + "\n")
    for path in summary.written:
        out.write(f"wrote {path}\n")
    return 0


def verify_command(args: argparse.Namespace, stdout: TextIO | None = None, stderr: TextIO | None = None) -> int:
    """Check ``args.folder``'s result files against this engine; 0 when all agree, 1 when one does not,
    2 when there is nothing to check."""
    from .verify import summary_line, verify_campaign

    out = sys.stdout if stdout is None else stdout
    err = sys.stderr if stderr is None else stderr
    folder = _campaign_folder(args.folder, "verify", err)
    if folder is None:
        return 2

    def progress(done: int, total: int, check) -> None:
        if check.skipped:
            err.write(f"wpgen verify: not checked {check.file}: {check.skipped}\n")
        for problem in check.problems:
            err.write(f"wpgen verify: {check.file}: {problem}\n")
        if not args.quiet:
            path = "" if check.skipped else f" (on {check.checked_on})" if check.made_on == check.checked_on \
                else f" (made on {check.made_on or 'an unrecorded path'}, checked on {check.checked_on})"
            err.write(f"[{done}/{total}] {check.file}: {check.members} members, "
                      f"{'ok' if check.ok else 'not checked' if check.skipped else 'DIFFERS'}{path}\n")

    try:
        checks = verify_campaign(folder, progress, workers=args.workers, own_path=not args.this_path)
    except (ValueError, OSError) as exc:
        err.write(f"wpgen verify: error: {_one_line(exc)}\n")
        return 2
    out.write(summary_line(checks) + "\n")
    return 1 if any(c.problems for c in checks) else 0


# ---- stand-alone entry point -----------------------------------------------------------------------
def build_parser(prog: str = "python -m wpgen_experiments") -> argparse.ArgumentParser:
    """A parser with just the ``experiment``, ``report`` and ``verify`` subcommands."""
    parser = Parser(prog=prog, description="WPgen evaluation campaigns: run them, report on them, verify them.")
    sub = parser.add_subparsers(dest="command", required=True, metavar="{experiment,report,verify}")
    add_subcommands(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m wpgen_experiments``; returns the exit status."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:
        return int(exc.code or 0)
    return args.handler(args)
