"""Reference models used only by the tests: MSS's functions in their matrix and scalar forms.

The simulators run the lane forms in :mod:`pytest_wpgen.vessels` (written out for the
vectorised lockstep kernels); the tests check those against these, which follow the MSS
sources line by line (NED frame, metres, radians, SI units).  Compiled without numba's
on-disk cache: a cached reference would not notice a change of the package code it calls.
"""
