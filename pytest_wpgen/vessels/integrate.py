"""The one fixed-step integrator: the classic four-stage Runge-Kutta step (MSS ``rk4``).

MSS calls ``x = rk4(@model, h, x, u...)`` with the input held over the step.  A
compiled closed loop cannot take the model as a run-time argument and still be
cached by numba, so :func:`make_rk4_step` builds, once per model, a compiled
step bound to that model.  The model contract is MSS's ``xdot = f(x, u)``
written without allocation::

    f(x, u, params, xdot) -> None     # fills xdot (same shape as x)

``u`` and ``params`` are whatever the model needs (arrays, tuples, scalars).
"""

from __future__ import annotations

from collections.abc import Callable

from .jit import compiled


def make_rk4_step(model: Callable) -> Callable:
    """Return a compiled ``rk4_step(x, u, params, h, work)`` bound to ``model``.

    ``x`` (n,) is advanced in place by one step of length ``h`` (s); ``work`` is a
    caller-owned (5, n) scratch array (k1..k4 and the stage state), so that a
    step allocates nothing.
    """

    @compiled
    def rk4_step(x, u, params, h, work):
        n = x.shape[0]
        k1 = work[0]
        k2 = work[1]
        k3 = work[2]
        k4 = work[3]
        stage = work[4]
        model(x, u, params, k1)
        for i in range(n):
            stage[i] = x[i] + 0.5 * h * k1[i]
        model(stage, u, params, k2)
        for i in range(n):
            stage[i] = x[i] + 0.5 * h * k2[i]
        model(stage, u, params, k3)
        for i in range(n):
            stage[i] = x[i] + h * k3[i]
        model(stage, u, params, k4)
        for i in range(n):
            x[i] = x[i] + (h / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])

    return rk4_step
