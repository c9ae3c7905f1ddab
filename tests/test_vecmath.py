"""The vector maths of the batched kernels: libmvec inside vectorised loops, same bits in every lane."""

from __future__ import annotations

import math
import re

import numba
import numpy as np
import pytest

from pytest_wpgen.vessels.kernel import vecmath as vm

@numba.njit(error_model="numpy")
def _mixed(x, y, out):
    for b in range(x.shape[0]):
        out[b] = (vm.sin(x[b]) + 2.0 * vm.cos(x[b]) + vm.atan2(y[b], x[b]) + vm.atan(y[b])
                  + vm.tan(0.1 * x[b]) + vm.exp(-0.1 * x[b]) + vm.asin(0.2 * y[b]) + vm.acos(0.2 * y[b])
                  + vm.tanh(y[b]) + vm.hypot(x[b], y[b]) + vm.pow(abs(x[b]) + 1.0, 0.5)
                  + vm.log(abs(y[b]) + 1.0) + vm.sinh(0.1 * y[b]) + vm.cosh(0.1 * y[b]))


def _reference(x, y):
    return (np.sin(x) + 2.0 * np.cos(x) + np.arctan2(y, x) + np.arctan(y) + np.tan(0.1 * x) + np.exp(-0.1 * x)
            + np.arcsin(0.2 * y) + np.arccos(0.2 * y) + np.tanh(y) + np.hypot(x, y) + np.sqrt(np.abs(x) + 1.0)
            + np.log(np.abs(y) + 1.0) + np.sinh(0.1 * y) + np.cosh(0.1 * y))


@pytest.fixture(scope="module")
def data():
    rng = np.random.default_rng(7)
    return rng.uniform(-20.0, 20.0, 53), rng.uniform(-4.9, 4.9, 53)


def test_agrees_with_libm(data):
    x, y = data
    out = np.empty_like(x)
    _mixed(x, y, out)
    np.testing.assert_allclose(out, _reference(x, y), rtol=1e-14, atol=1e-13)


def test_every_lane_gets_the_same_bits_wherever_it_sits(data):
    """A value computed alone (scalar wrapper) equals the same value inside a vectorised batch."""
    x, y = data
    batch = np.empty_like(x)
    _mixed(x, y, batch)
    alone = np.empty(1)
    for i in range(x.size):
        _mixed(x[i:i + 1], y[i:i + 1], alone)
        assert alone[0] == batch[i]
    shifted = np.empty(x.size - 3)            # the same values in other lanes of a smaller batch
    _mixed(x[3:], y[3:], shifted)
    np.testing.assert_array_equal(shifted, batch[3:])


def test_nan_and_inf_propagate(data):
    x = np.array([np.nan, np.inf, -np.inf, 0.0] * 4)
    out = np.empty_like(x)
    _mixed(x, np.zeros_like(x), out)
    assert np.isnan(out[0]) and not np.isfinite(out[1]) and np.isfinite(out[3])


def test_the_loop_is_vectorised_with_libmvec(data):
    """The machine code of the lane loop calls libmvec's vector functions of the chosen width."""
    path = vm.vector_path()
    if path == "scalar":
        pytest.skip("libmvec is not available here (scalar path): nothing to vectorise")
    x, y = data
    _mixed(x, y, np.empty_like(x))
    asm = _mixed.inspect_asm(_mixed.signatures[0])
    isa, width = next((isa, width) for name, isa, width, _ in vm.PATHS if name == path)
    called = set(re.findall(r"_ZGV\w+", asm))
    for name in ("sin", "cos", "atan", "exp", "tan"):
        assert f"_ZGV{isa}N{width}v_{name}" in called
    assert f"_ZGV{isa}N{width}vv_atan2" in called
    if path == "512":
        assert "zmm" in asm
    assert vm.vector_width() == width


def test_a_call_outside_any_loop_agrees_with_math():
    assert vm.vector_path() in ("512", "256", "128", "scalar")
    for value in (0.5, -3.0, 1e3):
        assert math.isclose(_scalar_sin(value), math.sin(value), rel_tol=1e-15, abs_tol=1e-16)


@numba.njit
def _scalar_sin(x):
    return vm.sin(x)


def test_a_bad_path_setting_is_refused(monkeypatch):
    monkeypatch.setenv("WPGEN_VECMATH", "1024")
    vm.vector_path.cache_clear()
    try:
        with pytest.raises(ValueError, match="WPGEN_VECMATH"):
            vm.vector_path()
    finally:
        monkeypatch.undo()
        vm.vector_path.cache_clear()
        vm.vector_path()


def test_the_supported_paths_are_widest_first_and_hold_this_process_path():
    paths = vm.supported_paths()
    assert vm.vector_path() in paths and paths[-1] == "scalar"
    widths = [next(w for name, _, w, _ in vm.PATHS if name == p) for p in paths[:-1]]
    assert widths == sorted(widths, reverse=True)
