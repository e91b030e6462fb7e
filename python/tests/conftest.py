"""Fixtures of the Python reader's tests: the vtpipe binary (VTPIPE_BINARY, as ctest sets
it) and recordings it makes."""

import os
import subprocess

import pytest

import vtpipe

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))


@pytest.fixture(scope="session")
def binary():
    path = os.environ.get("VTPIPE_BINARY")
    if not path or not os.path.exists(path):
        pytest.fail("VTPIPE_BINARY must name a built vtpipe executable (ctest sets it)")
    return path


def run(binary, *args):
    return subprocess.run([binary, *args], capture_output=True, text=True)


@pytest.fixture(scope="session")
def all_types_log(binary, tmp_path_factory):
    """8 s of tests/graphs/all_types.yaml (simulated clock): every recordable wire type."""
    path = str(tmp_path_factory.mktemp("all") / "all_types.vtlog")
    r = run(binary, "run", os.path.join(HERE, "graphs", "all_types.yaml"), "--duration", "8",
            "--set", f"record.path={path}")
    assert r.returncode == 0, r.stderr
    return path


@pytest.fixture(scope="session")
def small_log(all_types_log, tmp_path_factory):
    """The header of the all-types recording and its first 30 records: a small file with
    many streams and types, for the damage tests (the C++ tests use 30 records too)."""
    log = vtpipe.Log(all_types_log)
    offsets = log.offsets()
    with open(all_types_log, "rb") as f:
        data = f.read()
    path = str(tmp_path_factory.mktemp("small") / "small.vtlog")
    with open(path, "wb") as f:
        f.write(data[:int(offsets[30])])
    return path
