"""Self-adaptation under test: a Python callback that may change the navigation mid-run.

``vessel.simulate(plan, adaptation=callback, adaptation_period=1.0)`` runs the compiled
closed loop as before; every ``adaptation_period`` seconds of simulated time it hands
``callback`` an :class:`Observation` (the Monitor's input of a MAPE-K loop: time,
state, active leg, tracking errors, recent history) and the callback returns either
``None`` (keep the navigation) or a new navigation value of that vessel (the Execute
step).  Each change is recorded on the trajectory as an :class:`Adaptation`
``(time, before, after)`` and takes effect from ``time`` on.

How it runs.  The compiled loops are resumable: everything they carry from one step
to the next lives in one float64 array (each vessel module documents its layout),
so a loop can stop at any step and continue later, bit for bit.  The callback is
reached from inside the compiled loop through a C function pointer (a ctypes
callback, :data:`HOOK_TYPE`, passed as an argument so that ``cache=True`` still
holds): the crossing costs about 0.2 us, a whole call with a callback that does
nothing 0.3 - 1 us (3 - 13 % of a Mariner run at 1 Hz, 2 700 calls in 22 ms).  The
loop returns to Python only when the callback changed something (or failed), and
Python resumes it with the new navigation.  Returning to Python at every period
instead was measured at 7 - 13 us a period through numba's dispatcher (it types
every parameter record on each entry: +75 - 90 % at 1 Hz), and about 2 us calling
the compiled overload directly; ``numba.objmode`` inside the loop (0.4 us) cannot
be cached.  Without a callback the loop runs in one call with the hook disabled,
exactly as before.

A callback that raises, returns something that is not a navigation of the vessel,
or returns parameters the navigation (or the plan) refuses stops the run with an
:class:`AdaptationError` naming the callback and the time.
"""

from __future__ import annotations

import ctypes
import dataclasses
import math
from dataclasses import dataclass, field
from operator import itemgetter
from typing import Any, NamedTuple

import numpy as np

from .kernel.jit import compiled
from .kernel.logs import ROW_ATTITUDE, ROW_POSITION, ROW_VELOCITY, ROW_Y_E, ROW_Z_E

__all__ = ["AdaptationError", "Adaptation", "Observation", "ObservationWindow", "adaptation_steps",
           "callback_name"]

#: C signature of the supervisory hook the compiled loops call: ``hook(steps_done) -> 0 | 1``
#: (0: go on; 1: stop, the run's state is saved in the carried array).
HOOK_TYPE = ctypes.CFUNCTYPE(ctypes.c_int64, ctypes.c_int64)


def _never_called(steps):          # pragma: no cover - the loops skip the hook when the period is 0
    return 0


#: The hook passed when there is no callback (the loops never call it: period 0).
NO_HOOK = HOOK_TYPE(_never_called)


def release_hook(hook) -> None:
    """Break the reference cycle numba leaves on a ctypes function it was given.

    numba reads the C address with ``ctypes.cast``, which stores the function in its
    own ``_objects``: the hook - and with it the run's supervisor and 10 MB log -
    would then wait for the garbage collector instead of being freed on return (and
    the next run would pay fresh page faults for its log).  Call after the last use.
    """
    objects = getattr(hook, "_objects", None)
    if isinstance(objects, dict):
        for key in [key for key, value in objects.items() if value is hook]:
            del objects[key]


# Why a compiled loop returned (its second result).
RAN = 0             # reached ``stop``
LAST_WAYPOINT = 1   # the last waypoint became active (early stop)
DIVERGED = 2        # the state became non-finite
HOOK_STOP = 3       # the hook asked to stop (navigation changed, or the callback failed)


@compiled(inline="always")
def step_status(finite: bool, k: int, n_wpt: int, stop_at_last_waypoint: bool) -> int:
    """Why a closed loop stops after a step: ``DIVERGED``, ``LAST_WAYPOINT``, or ``RAN`` (go on)."""
    if not finite:
        return DIVERGED
    if stop_at_last_waypoint and k == n_wpt - 1:
        return LAST_WAYPOINT
    return RAN


class AdaptationError(ValueError):
    """The adaptation callback raised, or returned a value the vessel cannot use.

    ``callback`` is the callback's name, ``time`` the simulated time (s) of the call,
    ``trajectory`` the run up to that time (a :class:`~pytest_wpgen.vessels.Trajectory`
    with the adaptations made before), so that the case can still be reported.
    """

    def __init__(self, message: str, *, callback: str = "", time: float = math.nan, trajectory: Any = None):
        super().__init__(message)
        self.callback = callback
        self.time = time
        self.trajectory = trajectory


class Adaptation(NamedTuple):
    """One change of navigation: in effect from ``time`` (s) on, ``before`` -> ``after``."""

    time: float
    before: Any
    after: Any

    def changes(self) -> dict[str, tuple[Any, Any]]:
        """``{parameter: (before, after)}`` of the parameters that changed."""
        return {f.name: (getattr(self.before, f.name), getattr(self.after, f.name))
                for f in dataclasses.fields(self.after)
                if getattr(self.before, f.name) != getattr(self.after, f.name)}

    def describe(self) -> str:
        """``"t = 120.0 s: delta_h 500 -> 800"`` (every changed parameter)."""
        changes = ", ".join(f"{name} {_short(a)} -> {_short(b)}" for name, (a, b) in self.changes().items())
        return f"t = {format_time(self.time)} s: {changes or 'no change'}"


def _short(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, tuple):
        return "(" + ", ".join(_short(v) for v in value) + ")"
    return repr(value)


def format_time(t: float) -> str:
    """A simulated time for messages: ``120.0``, ``2.45`` (no float noise)."""
    return repr(round(float(t), 6))


def callback_name(callback: Any) -> str:
    """The name errors use for ``callback``: a function's qualified name, or an object's class."""
    name = getattr(callback, "__qualname__", None) or getattr(callback, "__name__", None)
    if name is None:
        inner = getattr(callback, "func", None)          # functools.partial
        if inner is not None and inner is not callback:
            return callback_name(inner)
        name = type(callback).__qualname__
    return str(name)


def adaptation_steps(period: Any, h: float) -> int:
    """``adaptation_period`` (s) as a whole number of steps of ``h``, or ``ValueError`` naming it."""
    try:
        value = float(period)
    except (TypeError, ValueError):
        raise ValueError(f"adaptation_period must be a number of seconds; got {period!r}") from None
    if not math.isfinite(value) or value <= 0.0:
        raise ValueError(f"adaptation_period must be a positive number of seconds; got {period!r}")
    steps = round(value / h)
    if steps < 1 or abs(steps * h - value) > 1e-9 * max(1.0, value):
        raise ValueError(f"adaptation_period = {period!r} s is not a multiple of the sample time h = {h} s")
    return int(steps)


@dataclass(frozen=True, slots=True, eq=False)
class ObservationWindow:
    """Samples ``start`` .. ``stop - 1`` of a running simulation (read-only numpy views, no copies).

    Fields as in :class:`~pytest_wpgen.vessels.Trajectory`: ``t`` (K,) s, ``position``
    (K, 3) m, ``attitude`` (K, 3) roll, pitch, yaw (rad), ``velocity`` (K, 6),
    ``cross_track`` and ``vertical_track`` (K,) m, ``leg`` (K,) active leg (-1 after
    the last waypoint).
    """

    _run: Any = field(repr=False)
    start: int
    stop: int

    def _rows(self, first: int, n: int) -> np.ndarray:
        return _readonly(self._run.log[first:first + n, self.start:self.stop].T if n > 1
                         else self._run.log[first, self.start:self.stop])

    @property
    def t(self) -> np.ndarray:
        return _readonly(self._run.t[self.start:self.stop])

    @property
    def position(self) -> np.ndarray:
        return self._rows(ROW_POSITION, 3)

    @property
    def attitude(self) -> np.ndarray:
        return self._rows(ROW_ATTITUDE, 3)

    @property
    def velocity(self) -> np.ndarray:
        return self._rows(ROW_VELOCITY, 6)

    @property
    def cross_track(self) -> np.ndarray:
        return self._rows(ROW_Y_E, 1)

    @property
    def vertical_track(self) -> np.ndarray:
        return self._rows(ROW_Z_E, 1)

    @property
    def leg(self) -> np.ndarray:
        k = self._run.k_used[self.start:self.stop]
        return _readonly(np.where(k < self._run.n_waypoints - 1, k, -1))

    def __len__(self) -> int:
        return self.stop - self.start


class Observation(tuple):
    """What an adaptation callback sees at simulated time :attr:`t` (immutable).

    Samples ``0 .. step - 1`` of the run (rows of times ``< t``) are observable through
    :meth:`recent` (read-only views into the run's log: cheap, no copies, and final:
    a logged row never changes).  A navigation returned by the callback is in effect
    from ``t`` on.  Everything but :attr:`step` and :attr:`navigation` is computed on
    access.  (A tuple underneath: it is built at every call, about 0.15 us.)
    """

    __slots__ = ()

    _run = property(itemgetter(0))
    step = property(itemgetter(1), doc="Steps simulated so far; the next one starts at t = step h.")
    navigation = property(itemgetter(2), doc="The navigation in effect up to t.")

    # -- when, where ------------------------------------------------------------
    @property
    def t(self) -> float:
        """Simulated time (s)."""
        return self.step * self._run.h

    @property
    def h(self) -> float:
        """Sample time (s)."""
        return self._run.h

    @property
    def vessel(self) -> Any:
        """The simulated :class:`~pytest_wpgen.vessels.Vessel` (its ``navigation`` is the initial one)."""
        return self._run.vessel

    @property
    def waypoints(self) -> Any:
        """The plan being followed (:class:`~pytest_wpgen.Waypoints`)."""
        return self._run.plan

    @property
    def adaptations(self) -> tuple[Adaptation, ...]:
        """The adaptations made before ``t`` (the Knowledge of what was already done)."""
        return tuple(a for a in self._run.adaptations if a.time < self.t)

    # -- guidance -----------------------------------------------------------------
    @property
    def waypoint_index(self) -> int:
        """Index of the active waypoint (0-based; the active leg runs from it to the next)."""
        return self._run.waypoint_index_after(self.step)

    @property
    def leg(self) -> int:
        """Active leg 0 .. N-2, or -1 once the last waypoint is active."""
        k = self.waypoint_index
        return k if k < self._run.n_waypoints - 1 else -1

    @property
    def leg_start(self) -> float:
        """Time (s) at which the active leg began (``t`` itself if it begins now)."""
        return self._leg_start_row() * self._run.h

    def _leg_start_row(self) -> int:
        # k_used never decreases: the first row using the active index, or ``step`` if none does yet
        return int(np.searchsorted(self._run.k_used[:self.step], self.waypoint_index, side="left"))

    @property
    def cross_track(self) -> float:
        """Horizontal cross-track error y_e (m) of the latest sample (time t - h)."""
        return float(self._run.log[ROW_Y_E, self.step - 1]) if self.step > 0 else 0.0

    @property
    def vertical_track(self) -> float:
        """Vertical-track error z_e (m) of the latest sample (time t - h); 0 for a ship."""
        return float(self._run.log[ROW_Z_E, self.step - 1]) if self.step > 0 else 0.0

    # -- vessel state at t --------------------------------------------------------------
    @property
    def state(self) -> np.ndarray:
        """The vessel's raw state vector at ``t`` (layout in its module's docstring); a small copy."""
        return _readonly(self._run.state_at(self.step).copy())

    @property
    def position(self) -> np.ndarray:
        """NED position (m) at ``t``."""
        return self._run.state_fields(self.step)[0]

    @property
    def attitude(self) -> np.ndarray:
        """Roll, pitch, yaw (rad) at ``t``."""
        return self._run.state_fields(self.step)[1]

    @property
    def velocity(self) -> np.ndarray:
        """Body velocities u v w (m/s), p q r (rad/s) at ``t``."""
        return self._run.state_fields(self.step)[2]

    # -- history ------------------------------------------------------------------------
    def recent(self, seconds: float | None = None, *, current_leg: bool = False) -> ObservationWindow:
        """The samples of the last ``seconds`` (all so far when None), only those of the
        active leg with ``current_leg``."""
        start = 0
        if seconds is not None:
            seconds = float(seconds)
            if not seconds >= 0.0:
                raise ValueError(f"recent() needs a window of seconds >= 0; got {seconds!r}")
            start = max(0, self.step - int(round(min(seconds, 1e15) / self._run.h)))
        if current_leg:
            start = max(start, self._leg_start_row())
        return ObservationWindow(self._run, start, self.step)

    def __repr__(self) -> str:
        return (f"Observation(t={format_time(self.t)} s, leg={self.leg}, "
                f"navigation={type(self.navigation).__name__})")


_new_observation = tuple.__new__


def _readonly(a: np.ndarray) -> np.ndarray:
    a = a.view()
    a.setflags(write=False)
    return a


class Supervisor:
    """The Python side of the hook: calls the user's callback, checks what it returns.

    One per adapted simulation; ``HOOK_TYPE(supervisor)`` is handed to the compiled loop.
    It never lets an exception escape into the C call (ctypes would swallow it): a
    failure is kept in :attr:`error` and the loop is told to stop.
    """

    def __init__(self, callback, vessel, plan, navigation, log, k_used, k_after, carry, t, k_row=None):
        self.callback = callback
        self.vessel = vessel
        self.plan = plan
        self.n_waypoints = plan.n
        self.h = vessel.h
        self.navigation = navigation
        self.log = log
        self.k_used = k_used
        self.k_after = k_after
        self.carry = carry
        self.k_row = k_row           # row of the active waypoint index in ``carry`` (lockstep kernels,
        self.t = t                   # which log no ``k_after``: it is the next row's ``k_used``)
        self.adaptations: list[Adaptation] = []
        self.pending = None
        self.error: tuple[int, str, BaseException] | None = None
        self._fields_cache: tuple[int, tuple] | None = None
        self.live_step = -1          # the step of the callback running now, -1 between calls
        self.rows_done = 0           # rows of the log written so far

    # -- read access for observations ---------------------------------------------------
    def waypoint_index_after(self, step: int) -> int:
        """The active waypoint index after ``step`` steps (0 before the first)."""
        if step <= 0:
            return 0
        if self.k_after is not None:
            return int(self.k_after[step - 1])
        if step == self.live_step or step >= self.rows_done:
            return int(self.carry[self.k_row])
        return int(self.k_used[step])

    def state_at(self, step: int) -> np.ndarray:
        if step != self.live_step:
            raise RuntimeError(
                "Observation.state is the live state of the simulation and is readable only while "
                "the callback runs; copy it to keep it (position, attitude and velocity stay readable)")
        return self.carry[:self.vessel._layout.n_state]

    def state_fields(self, step: int) -> tuple:
        if self._fields_cache is not None and self._fields_cache[0] == step:
            return self._fields_cache[1]
        if step == self.live_step:
            fields = tuple(_readonly(np.array(a, dtype=np.float64))
                           for a in self.vessel._state_fields(self.carry[:self.vessel._layout.n_state].copy()))
        elif step < self.rows_done:       # later on, the row of that time holds the same values
            column = self.log[:, step]
            fields = tuple(_readonly(column[a:a + n].copy())
                           for a, n in ((ROW_POSITION, 3), (ROW_ATTITUDE, 3), (ROW_VELOCITY, 6)))
        else:
            raise RuntimeError(f"the state at t = {format_time(step * self.h)} s was never reached")
        self._fields_cache = (step, fields)
        return fields

    # -- the hook -----------------------------------------------------------------------
    def __call__(self, steps: int) -> int:
        self.rows_done = self.live_step = steps
        try:
            result = self.callback(_new_observation(Observation, (self, steps, self.navigation)))
        except BaseException as exc:  # noqa: BLE001 -- reported by simulate, never lost in ctypes
            self.error = (steps, "raised", exc)
            return 1
        finally:
            self.live_step = -1
        if result is None or result is self.navigation:
            return 0
        try:
            return self._adopt(result, steps)
        except BaseException as exc:  # noqa: BLE001
            self.error = (steps, "internal", exc)
            return 1

    def _adopt(self, result: Any, steps: int) -> int:
        expected = type(self.vessel.navigation)
        if not isinstance(result, expected):
            self.error = (steps, "type", TypeError(type(result).__name__))
            return 1
        if result == self.navigation:
            return 0
        try:
            checked = dataclasses.replace(result)          # re-runs the navigation's own validation
            self.vessel.validate_plan(self.plan, checked)  # e.g. R_switch against the leg lengths
        except (ValueError, TypeError) as exc:
            self.error = (steps, "invalid", exc)
            return 1
        self.pending = checked
        return 1

    def failure(self, trajectory: Any) -> BaseException:
        """The exception to raise for :attr:`error` (KeyboardInterrupt & co. unchanged)."""
        steps, kind, exc = self.error
        if not isinstance(exc, Exception):
            return exc
        name = callback_name(self.callback)
        when = format_time(steps * self.h)
        nav = type(self.vessel.navigation).__name__
        if kind == "raised":
            message = f"adaptation callback {name!r} raised at t = {when} s: {type(exc).__name__}: {exc}"
        elif kind == "type":
            message = (f"adaptation callback {name!r} returned a {exc} at t = {when} s; "
                       f"expected a {nav} or None")
        elif kind == "invalid":
            message = f"adaptation callback {name!r} returned an invalid {nav} at t = {when} s: {exc}"
        else:
            message = f"adaptation of callback {name!r} failed at t = {when} s: {type(exc).__name__}: {exc}"
        error = AdaptationError(message, callback=name, time=steps * self.h, trajectory=trajectory)
        error.__cause__ = exc
        return error
