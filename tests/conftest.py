"""Fixtures shared by test files."""

import pytest


@pytest.fixture(scope="session")
def paper_tiny(tmp_path_factory):
    """One finished ``gnet paper`` run of the hidden tiny preset (a folder), made once per
    session for the tests that read its files (tests/test_docs.py, tests/test_schema.py)."""
    from gnet.cli import main

    out = tmp_path_factory.mktemp("paper") / "tiny"
    assert main(["paper", "--preset", "tiny", "--no-progress", "--out", str(out)]) == 0
    return out
