"""What the property-based fuzzers (test_fuzz_*.py, python3-hypothesis) share: their settings
(derandomized by default, ten times the examples with CORTEXFLOW_FULL_VALIDATION=1, new ones
with CORTEXFLOW_FUZZ_RANDOM=1, no example database in the source tree) and a time limit per
example that turns a hang into a failure."""

import contextlib
import os
import signal

from hypothesis import HealthCheck, settings

FULL = os.environ.get("CORTEXFLOW_FULL_VALIDATION") == "1"


def fuzz_settings(examples):
    return settings(max_examples=examples * (10 if FULL else 1), deadline=None, database=None,
                    derandomize=os.environ.get("CORTEXFLOW_FUZZ_RANDOM") != "1", print_blob=True,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                           HealthCheck.filter_too_much])


class Hang(BaseException):
    """An example ran past its time limit (a BaseException: nothing under test catches it)."""


@contextlib.contextmanager
def time_limit(seconds):
    def alarm(signum, frame):
        raise Hang(f"no answer within {seconds} s")

    previous = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
