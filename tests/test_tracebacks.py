"""A marked test's exception leaves it with a traceback pytest can report (no line-less entry)."""

from pytest_wpgen.plugin.tracebacks import without_lineless_entries


def _raise(error):
    raise error


def _lineless(function):
    function.__code__ = function.__code__.replace(co_linetable=b"")
    return function


@_lineless
def _calls_raise(error):
    _raise(error)


def _entries(error):
    entries, tb = [], error.__traceback__
    while tb is not None:
        entries.append((tb.tb_frame.f_code.co_name, tb.tb_lineno))
        tb = tb.tb_next
    return entries


def _caught(function, *args):
    try:
        function(*args)
    except BaseException as error:   # noqa: BLE001 - the test looks at any exception
        return error
    raise AssertionError("nothing was raised")


def test_line_less_entries_leave_and_the_others_stay_in_order():
    error = _caught(_calls_raise, KeyError("k"))
    assert [name for name, line in _entries(error)] == ["_caught", "_calls_raise", "_raise"]
    assert without_lineless_entries(error) is error
    assert [name for name, _ in _entries(error)] == ["_caught", "_raise"]
    assert all(line is not None for _, line in _entries(error))


def test_causes_and_contexts_are_cleaned_too_even_in_a_cycle():
    inner = _caught(_calls_raise, ValueError("inner"))
    outer = _caught(_calls_raise, KeyboardInterrupt())
    outer.__context__ = inner
    inner.__context__ = outer          # a cycle: each is visited once
    without_lineless_entries(outer)
    assert all(line is not None for _, line in _entries(outer) + _entries(inner))

