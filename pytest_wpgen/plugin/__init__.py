"""pytest glue, and only that: the hooks (:mod:`.hooks`, the ``pytest11`` entry point), the options
(:mod:`.options`), the ``@wpgen.search`` marker (:mod:`.marker`) and the terminal report (:mod:`.terminal`).

Nothing here is imported with :mod:`pytest_wpgen` except the marker, which imports pytest only
when it decorates a test.
"""
