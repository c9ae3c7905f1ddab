"""The NPS AUV's state derivative in array form (MSS ``npsauv.m``): the simulator's tuple form
:func:`~pytest_wpgen.vessels.npsauv.model.state_rates` called on a (17,) array.
"""

from __future__ import annotations

from pytest_wpgen.vessels.kernel import compiled
from pytest_wpgen.vessels.kernel.vecmath import cos, sin
from pytest_wpgen.vessels.npsauv.model import N_STATE, state_rates


@compiled(inline="always", cache=False)
def as_state(a):
    """The 17 entries of the 1-D array ``a`` as a tuple."""
    return (a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7], a[8], a[9], a[10], a[11],
            a[12], a[13], a[14], a[15], a[16])


@compiled(cache=False)
def npsauv_derivatives(x, u, params, xdot):
    """State derivative of the NPS AUV (MSS ``npsauv.m``), written into ``xdot`` (17,).

    The array form of :func:`state_rates`: ``x`` (17,), ``u = (u_com, V_c,
    beta_c, w_c)`` with the command (5,) (rad, rad, rad, rad, RPM) and the ocean
    current: speed (m/s) and direction (rad) in NED, heave speed (m/s) in BODY.
    ``params`` from :func:`model_records`.
    """
    u_com, v_c_abs, beta_c, w_c = u
    command = (u_com[0], u_com[1], u_com[2], u_com[3], u_com[4])
    rates = state_rates(as_state(x), (command, (v_c_abs, cos(beta_c), sin(beta_c), w_c)), params)
    for i in range(N_STATE):
        xdot[i] = rates[i]
