"""``Vessel.simulate_batch``: many plans in lockstep, each lane exactly its own single run.

For a vessel with a lockstep kernel (an MSS :class:`Vessel`) these check the kernel; for one
without, the base default (a loop over ``simulate``) — the same promises either way.
"""

from __future__ import annotations

import dataclasses
import pickle

import numpy as np
import pytest

from pytest_wpgen import Waypoints, vessels
from pytest_wpgen.vessels import LeanTrajectory, Trajectory, Vessel
from pytest_wpgen.vessels.adaptation import DIVERGED, NO_HOOK
from pytest_wpgen.vessels.kernel.lockstep import RUNNING
from pytest_wpgen.vessels.mariner import Mariner

from .mss_reference import assert_reproduces, load_reference, reference_names

FIELDS = ("t", "position", "attitude", "velocity", "leg", "cross_track", "vertical_track")
T_SHORT = {"mariner": 900.0, "remus100": 300.0, "npsauv": 300.0}


#: The vessels with a lockstep kernel (a user vessel batches through the base loop, tested below).
BATCHED = [n for n in vessels.names() if isinstance(vessels.get(n), Vessel)]


@pytest.fixture(scope="module", params=BATCHED)
def vessel(request):
    return vessels.get(request.param)


def assert_same_run(a: Trajectory, b: Trajectory) -> None:
    """Bit-identical trajectories (every field, every signal, the verdicts)."""
    for name in FIELDS:
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert a.signals.keys() == b.signals.keys()
    for name in a.signals:
        np.testing.assert_array_equal(a.signals[name], b.signals[name], err_msg=name)
    assert (a.switch_times, a.reached_all, a.diverged) == (b.switch_times, b.reached_all, b.diverged)


def perturbed(vessel, seed: int, n: int) -> list[Waypoints]:
    """``n`` plans: the default one with its later waypoints moved within the search box."""
    rng = np.random.default_rng(seed)
    base = vessel.default_waypoints.array
    plans = []
    while len(plans) < n:
        moved = base.copy()
        moved[1:, :2] += rng.uniform(-0.5, 0.5, moved[1:, :2].shape) * vessel.delta
        try:
            plans.append(vessel.validate_plan(moved))
        except ValueError:
            continue
    return plans


def test_every_golden_run_holds_in_every_lane_of_a_batch(vessel):
    """All MSS reference runs of the vessel side by side (and again in another order): each lane meets
    the golden tolerances."""
    refs = [load_reference(name) for name in reference_names(vessel.name)]
    assert refs, "no MSS reference runs"
    order = list(range(len(refs))) + list(reversed(range(len(refs))))
    t_final = refs[0].t_final
    assert all(ref.t_final == t_final for ref in refs)
    if "max_depth" in {f.name for f in dataclasses.fields(vessel)}:   # MSS's plans may exceed the rating
        vessel = dataclasses.replace(vessel, max_depth=None)          # (as in the vessel's golden tests)
    lanes = vessel.simulate_batch([refs[j].waypoints for j in order], t_final=t_final, stop_at_last_waypoint=False)
    assert len(lanes) == len(order)
    for j, lane in zip(order, lanes):
        assert_reproduces(lane, refs[j])


def test_a_lane_is_the_single_run_and_never_depends_on_its_neighbours(vessel):
    plans = perturbed(vessel, 11, 11)
    t_final = T_SHORT[vessel.name]
    batch = vessel.simulate_batch(plans, t_final=t_final)
    for plan, lane in zip(plans, batch):
        assert_same_run(lane, vessel.simulate(plan, t_final=t_final))
    # the same plans in other lanes of batches of other sizes
    moved = vessel.simulate_batch(plans[5:] + plans[:5], t_final=t_final)
    for lane, expected in zip(moved, batch[5:] + batch[:5]):
        assert_same_run(lane, expected)
    pair = vessel.simulate_batch([plans[3], plans[3]], t_final=t_final)
    assert_same_run(pair[0], batch[3])
    assert_same_run(pair[1], batch[3])


def test_lanes_stop_on_their_own(vessel):
    """Early stop is per lane: a short plan ends at its own last switch while a long one goes on."""
    plan = vessel.default_waypoints
    short = Waypoints(plan.array[:3])
    lanes = vessel.simulate_batch([plan, short, plan])
    singles = [vessel.simulate(plan), vessel.simulate(short)]
    assert_same_run(lanes[0], singles[0])
    assert_same_run(lanes[1], singles[1])
    assert_same_run(lanes[2], singles[0])
    assert len(lanes[1].t) < len(lanes[0].t)
    assert lanes[1].reached_all and lanes[0].reached_all


def test_measurement_noise_is_per_lane(vessel):
    plans = perturbed(vessel, 5, 3)
    t_final = T_SHORT[vessel.name]
    lanes = vessel.simulate_batch(plans, t_final=t_final, noise_seeds=[7, None, 8])
    assert_same_run(lanes[0], vessel.simulate(plans[0], t_final=t_final, noise_seed=7))
    assert_same_run(lanes[1], vessel.simulate(plans[1], t_final=t_final))
    assert_same_run(lanes[2], vessel.simulate(plans[2], t_final=t_final, noise_seed=8))


def test_the_lean_log_holds_the_full_runs_values(vessel):
    plans = perturbed(vessel, 3, 4)
    t_final = T_SHORT[vessel.name]
    full = vessel.simulate_batch(plans, t_final=t_final, stop_at_last_waypoint=False)
    lean = vessel.simulate_batch(plans, t_final=t_final, stop_at_last_waypoint=False, log="lean")
    for f, l in zip(full, lean):
        assert isinstance(l, LeanTrajectory)
        np.testing.assert_array_equal(l.leg, f.leg)
        np.testing.assert_array_equal(l.position, f.position)
        np.testing.assert_array_equal(l.attitude, f.attitude)
        np.testing.assert_array_equal(l.surge, f.velocity[:, 0])
        np.testing.assert_array_equal(l.sway, f.velocity[:, 1])
        np.testing.assert_array_equal(l.t, f.t)
        np.testing.assert_array_equal(l.leg_counts(), f.leg_counts())
        assert (l.switch_times, l.reached_all, l.diverged) == (f.switch_times, f.reached_all, f.diverged)
        assert l.n_legs == f.n_legs and l.duration == f.duration
        assert not l.x.flags.writeable


def test_a_diverging_lane_stops_alone():
    """A lane whose state becomes non-finite stops as diverged at that step; its neighbours run on
    untouched (white box: one lane's state is poisoned between two calls of the lockstep loop)."""
    ship = vessels.get("mariner")
    plan = ship.default_waypoints
    n = int(round(600.0 / ship.h)) + 1
    lanes = 4                                # capacity 4, three lanes used
    wpt = np.stack([plan.array] * lanes)
    n_wpt = np.full(lanes, plan.n)
    noise = np.zeros((1, 4, lanes))
    log = np.empty((n, ship._layout.n_rows, lanes))
    legs = np.empty((n, lanes), dtype=np.int16)
    carry = np.empty((ship._layout.n_carry, lanes))
    status = np.full(lanes, RUNNING)
    rows, k_end = np.zeros(lanes, dtype=np.int64), np.zeros(lanes, dtype=np.int64)
    ship._initial_lanes(wpt, n_wpt, ship.navigation, carry)
    loop, args = ship._lockstep(False, wpt, n_wpt, noise, ship.navigation)
    loop(0, 100, 0, NO_HOOK, 3, carry, log, legs, n_wpt, True, False, status, rows, k_end, args)
    assert list(status[:3]) == [RUNNING] * 3 and list(rows[:3]) == [100] * 3
    carry[1, 1] = np.nan                    # lane 1's sway speed
    loop(100, n, 0, NO_HOOK, 3, carry, log, legs, n_wpt, True, False, status, rows, k_end, args)
    assert list(status[:3]) == [RUNNING, DIVERGED, RUNNING]
    assert list(rows[:3]) == [n, 101, n]
    np.testing.assert_array_equal(log[:, :, 0], log[:, :, 2])
    single = ship.simulate(plan, t_final=600.0)
    np.testing.assert_array_equal(log[:, :3, 0], single.position)


def test_batches_beyond_one_kernel_run_in_chunks(monkeypatch):
    ship = vessels.get("mariner")
    plans = perturbed(ship, 4, 5)
    monkeypatch.setattr("pytest_wpgen.vessels.base.MAX_LANES", 2)
    lanes = ship.simulate_batch(plans, t_final=200.0)
    assert len(lanes) == 5
    for plan, lane in zip(plans, lanes):
        assert_same_run(lane, ship.simulate(plan, t_final=200.0))


def test_bad_input_names_the_plan():
    ship = vessels.get("mariner")
    plan = ship.default_waypoints
    with pytest.raises(ValueError, match="plan 1: .*R_switch"):
        ship.simulate_batch([plan, [[0, 0], [100, 0], [3000, 0]]])
    with pytest.raises(ValueError, match="noise_seeds"):
        ship.simulate_batch([plan, plan], noise_seeds=[1])
    with pytest.raises(ValueError, match="log"):
        ship.simulate_batch([plan], log="tiny")
    with pytest.raises(TypeError, match="sequence of waypoint sets"):
        ship.simulate_batch(iter([plan]))
    with pytest.raises(ValueError, match="t_final"):
        ship.simulate_batch([plan], t_final=-1.0)
    assert ship.simulate_batch([]) == []


class _OwnSimulate(Mariner):
    """A vessel whose class overrides simulate(): simulate_batch goes through it (the base default)."""

    def simulate(self, waypoints=None, **kwargs):
        kwargs["t_final"] = kwargs.get("t_final") or 200.0
        return super().simulate(waypoints, **kwargs)


def test_the_default_batch_is_a_loop_over_simulate():
    ship = _OwnSimulate()
    plan = ship.default_waypoints
    lanes = ship.simulate_batch([plan, plan])
    assert all(lane.duration <= 200.0 for lane in lanes)
    assert_same_run(lanes[0], ship.simulate(plan))
    lean = ship.simulate_batch([plan], log="lean")[0]
    np.testing.assert_array_equal(lean.yaw, lanes[0].attitude[:, 2])


def test_an_adapted_batch_runs_lane_by_lane():
    ship = vessels.get("mariner")
    plans = perturbed(ship, 2, 2)

    def slower(obs):
        if obs.t == 100.0:
            return dataclasses.replace(obs.navigation, delta_h=900.0)
        return None

    lanes = ship.simulate_batch(plans, t_final=300.0, adaptation=slower)
    for plan, lane in zip(plans, lanes):
        single = ship.simulate(plan, t_final=300.0, adaptation=slower)
        assert_same_run(lane, single)
        assert len(lane.adaptations) == 1 and lane.adaptations[0].time == 100.0



def _records(value):
    """The record types (namedtuples) in a nest of tuples."""
    if isinstance(value, tuple):
        if hasattr(value, "_fields"):
            yield type(value)
        for item in value:
            yield from _records(item)


@pytest.mark.parametrize("name", BATCHED)
def test_the_records_a_kernel_reads_are_found_where_the_cache_looks_for_them(name):
    """numba's cache keys a loop by its argument types and finds a record type again by its module and
    name (``base.record_type``): a record defined away from its dataclass's module makes every process
    compile the loops again (the warm-start test, which is slow, sees that too)."""
    vessel = vessels.get(name)
    plan = vessel.validate_plan(vessel.default_waypoints)
    _, args = vessel._lockstep(True, plan.array[None].copy(), np.array([plan.n]), np.zeros((1, 4, 1)),
                               vessel.navigation)
    records = set(_records(args))
    assert records
    for record in records:
        assert pickle.loads(pickle.dumps(record)) is record, record


_VECTORISED = r"""
import re, sys
from pytest_wpgen import vessels
from pytest_wpgen.vessels.kernel import vecmath
vessel = vessels.get(sys.argv[1])
module = sys.modules[type(vessel).__module__.rsplit('.', 1)[0] + '.step']      # the vessel's closed loop
vessel.simulate_batch([vessel.default_waypoints] * 16, t_final=2.0, log="lean")
loop = module.closed_loop(True, 16)
step = loop.py_func.__globals__["_STEP"]            # the generated loop binds its step as a global
ir = step.inspect_llvm(step.signatures[0])
body = ir[ir.index("define"):]
body = body[:body.index("define linkonce_odr double @wpgen_vm_")] if "@wpgen_vm_" in body else body
isa, width = next((i, w) for name, i, w, _ in vecmath.PATHS if name == vecmath.vector_path())
print(vecmath.vector_path(), len(re.findall(rf"call <{width} x double> @_ZGV{isa}N{width}v+_\w+", body)),
      body.count("vector.body:"))
"""


@pytest.mark.slow
@pytest.mark.parametrize("name", BATCHED)
def test_the_lane_loop_is_vectorised_with_libmvec(name, tmp_path):
    """The compiled step of a batched vessel calls libmvec's vector functions in vectorised loops
    (checked in a fresh cache, whose LLVM IR numba can show)."""
    import os
    import subprocess
    import sys

    from pytest_wpgen.vessels.kernel import vecmath
    if vecmath.vector_path() == "scalar":
        pytest.skip("no libmvec here: the scalar path")
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    out = subprocess.run([sys.executable, "-c", _VECTORISED, name], env=env, capture_output=True, text=True,
                         check=True, timeout=1200).stdout.split()
    path, vector_calls, vector_loops = out[0], int(out[1]), int(out[2])
    assert path == vecmath.vector_path()
    assert vector_calls >= 3, vector_calls
    assert vector_loops >= 1, vector_loops             # every vessel's step vectorises its lane loop


_WARM = r"""
import sys
from pytest_wpgen import vessels
vessel = vessels.get(sys.argv[1])
module = sys.modules[type(vessel).__module__.rsplit('.', 1)[0] + '.step']      # the vessel's closed loop
vessel.simulate(t_final=5.0)
vessel.simulate_batch([vessel.default_waypoints] * 10, t_final=5.0, log="lean")
loops = [module.closed_loop(False, 1), module.closed_loop(True, 16)]
print(sum(sum(k.stats.cache_misses.values()) for k in loops), sum(sum(k.stats.cache_hits.values()) for k in loops))
"""


@pytest.mark.slow
@pytest.mark.parametrize("name", BATCHED)
def test_a_warm_start_compiles_nothing(name, tmp_path):
    """The lockstep loops are cached on disk: a second process loads them (every worker of a pool too)."""
    import os
    import subprocess
    import sys

    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    runs = [subprocess.run([sys.executable, "-c", _WARM, name], env=env, capture_output=True, text=True,
                           check=True, timeout=1200).stdout.split() for _ in range(2)]
    assert runs[0] == ["2", "0"]            # cold: both loops compiled
    assert runs[1] == ["0", "2"]            # warm: both loaded from the cache
