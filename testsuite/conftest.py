"""Shared pytest set-up: the suite runs through build/pycortexflow, so cortexflow is importable."""

import os

import pytest


def pytest_configure(config):
    config.addinivalue_line("markers", "full: full-size validation, run with CORTEXFLOW_FULL_VALIDATION=1")


@pytest.fixture(scope="session")
def full_validation():
    """True when the long, full-size validations were asked for."""
    return os.environ.get("CORTEXFLOW_FULL_VALIDATION", "0") == "1"
