"""Shared fixtures of the Python (fmpy) tests.

The tests drive the FMU that scripts/build_fmu.sh writes to target/fmu/TankSlosh.fmu
(or ${CARGO_TARGET_DIR}/fmu/TankSlosh.fmu; $TANKSLOSH_FMU overrides both), through the
installed package tankslosh (scripts/setup_env.sh installs it into .venv, editable).
"""

import os
import shutil

import pytest

import tankslosh


@pytest.fixture(scope="session")
def fmu_path() -> str:
    """Path of the built FMU; fails (not skips: CI must run these tests) when it is missing."""
    path = tankslosh.default_fmu_path()
    if not os.path.isfile(path):
        pytest.fail(
            f"FMU not found: {path}\n"
            "build it with `bash scripts/build_fmu.sh` (or run everything with `bash scripts/test.sh`)",
            pytrace=False,
        )
    return path


@pytest.fixture(scope="session")
def model_description(fmu_path):
    """The model description as fmpy reads it (with fmpy's schema validation)."""
    import fmpy

    return fmpy.read_model_description(fmu_path, validate=True)


@pytest.fixture(scope="session")
def unzipdir(fmu_path):
    """The FMU extracted once per session, shared by the FMU2Slave tests."""
    import fmpy

    path = fmpy.extract(fmu_path)
    yield path
    shutil.rmtree(path, ignore_errors=True)
