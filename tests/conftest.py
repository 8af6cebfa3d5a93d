"""Shared test set-up: Hypothesis is deterministic and bounded everywhere (CI or not)."""

import os

import pytest
from hypothesis import HealthCheck, settings

settings.register_profile(
    "ci",
    derandomize=True,
    deadline=None,
    max_examples=100,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
settings.register_profile("dev", parent=settings.get_profile("ci"), max_examples=50)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


@pytest.fixture(autouse=True, scope="session")
def _user_cache_directory(tmp_path_factory):
    """The cache key lives in the user cache directory: a fresh one for the tests, not the real one."""
    previous = os.environ.get("XDG_CACHE_HOME")
    os.environ["XDG_CACHE_HOME"] = str(tmp_path_factory.mktemp("user-cache"))
    yield
    if previous is None:
        del os.environ["XDG_CACHE_HOME"]
    else:
        os.environ["XDG_CACHE_HOME"] = previous


# Variables that change what the command line prints or reads: unset for every test that runs in ``project``.
CLEAN_ENVIRONMENT = ("NO_COLOR", "FORCE_COLOR", "AVALINT_OUTPUT_FORMAT", "AVALINT_NO_CACHE")


@pytest.fixture
def project(tmp_path, monkeypatch):
    """An empty working directory with no configuration above it that counts, and a clean environment."""
    monkeypatch.chdir(tmp_path)
    for name in CLEAN_ENVIRONMENT:
        monkeypatch.delenv(name, raising=False)
    return tmp_path


@pytest.fixture
def invoke():
    """Run ``avalint ARGS`` in-process with click's runner (stdout and stderr apart)."""
    from click.testing import CliRunner

    from avalint.cli import cli

    def run(*args, input=None, env=None):
        return CliRunner().invoke(cli, [str(a) for a in args], input=input, env=env, catch_exceptions=False)

    return run
