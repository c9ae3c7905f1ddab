"""Hypothesis strategies shared by the search tests: random feasible plans and their spaces."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from pytest_wpgen.engine.space import SearchSpace


@st.composite
def spaces(draw, dims=(2, 3)) -> SearchSpace:
    """A SearchSpace around a random feasible plan.

    Legs are between min_wp_distance and min_wp_distance + 4Δ long, so the
    spacing constraint binds for some individuals; AUV-like spaces (small
    spacing, large Δ, a depth limit) and ship-like ones (spacing ~ Δ) both occur.
    """
    dim = draw(st.sampled_from(dims))
    n = draw(st.integers(2, 7))
    delta = draw(st.floats(1.0, 400.0))
    min_wp = draw(st.floats(0.0, 2.0 * delta))
    seed = draw(st.integers(0, 2 ** 32 - 1))
    rng = np.random.default_rng(seed)
    points = [np.zeros(dim)]
    max_depth = None
    if dim == 3:
        max_depth = draw(st.floats(10.0, 500.0))
    for _ in range(n - 1):
        direction = rng.normal(size=dim)
        if dim == 3:
            direction[2] *= 0.1
        direction /= np.linalg.norm(direction)
        length = min_wp + rng.uniform(0.0, 4.0 * delta) + 1e-6
        step = points[-1] + length * direction
        if dim == 3:
            step[2] = abs(step[2]) % max_depth         # keep depth in [0, max_depth]
            if np.linalg.norm(step - points[-1]) < min_wp:
                step[:2] = points[-1][:2] + (min_wp + 1.0) * direction[:2] / np.linalg.norm(direction[:2])
                step[2] = points[-1][2]
        points.append(step)
    return SearchSpace(plan=np.array(points), delta=delta, min_wp_distance=min_wp, max_depth=max_depth)


def generator(seed: int) -> np.random.Generator:
    """A fresh numpy Generator for a test seed."""
    return np.random.default_rng(seed)


seeds = st.integers(0, 2 ** 32 - 1)
