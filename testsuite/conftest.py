"""Shared pytest set-up: the suite runs through build/pycortexflow, so cortexflow is importable."""

import os

import pytest


def pytest_configure(config):
    config.addinivalue_line("markers", "full: full-size validation, run with CORTEXFLOW_FULL_VALIDATION=1")


def pytest_collection_modifyitems(config, items):
    """Tests marked ``full`` run only with CORTEXFLOW_FULL_VALIDATION=1 (the default suite runs
    the reduced set, in the 20 minutes CI allows)."""
    if os.environ.get("CORTEXFLOW_FULL_VALIDATION", "0") == "1":
        return
    skip = pytest.mark.skip(reason="full validation only (CORTEXFLOW_FULL_VALIDATION=1)")
    for item in items:
        if "full" in item.keywords:
            item.add_marker(skip)


@pytest.fixture(scope="session")
def full_validation():
    """True when the long, full-size validations were asked for."""
    return os.environ.get("CORTEXFLOW_FULL_VALIDATION", "0") == "1"
