"""The run of one marked test, free of pytest: the case under test, checking the oracle over the
search's cases, shrinking the closest failure, the example database, time limits, progress, the
statistics a CI gate compares, and the words every report uses (:mod:`.describe`).
"""
