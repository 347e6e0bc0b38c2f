# The package under test is the build's (BUILD/python, put on sys.path by ctest's PYTHONPATH);
# the `blobcast` executable beside it renders the same scenes for the bit-for-bit comparisons.
import os
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(SOURCE, "scripts"))  # bench_peers.read_exr: an EXR reader without libraries

# The tests run on PoCL, with their kernel caches in the build folder (as tests/test_main.cpp).
os.environ.setdefault("BLOBCAST_DEVICE", "Portable Computing Language")


@pytest.fixture(scope="session")
def blobcast_binary():
    path = os.environ.get("BLOBCAST_BINARY")
    if not path or not os.path.exists(path):
        pytest.fail("BLOBCAST_BINARY must name the built blobcast executable (ctest sets it)")
    return path


@pytest.fixture(scope="session")
def source_dir():
    return SOURCE
