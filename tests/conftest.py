"""Fixtures shared by test files."""

import os

import pytest

# The commands default --workers to the cores available; the tests run them in-process
# (results never depend on the number of workers, which tests/test_ensemble.py checks).
os.environ.setdefault("GNET_WORKERS", "1")


@pytest.fixture(scope="session")
def paper_tiny(tmp_path_factory):
    """One finished ``gnet paper`` run of the hidden tiny preset (a folder), made once per
    session for the tests that read its files (tests/test_docs.py, tests/test_schema.py)."""
    from gnet.cli import main

    out = tmp_path_factory.mktemp("paper") / "tiny"
    assert main(["paper", "--preset", "tiny", "--no-progress", "--out", str(out)]) == 0
    return out
