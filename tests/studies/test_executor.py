"""The executors: the same numbers in chunks, in this process and on a dask cluster."""

import pandas as pd
import pytest
from helpers import random_designs
from typer.testing import CliRunner

from pneulaunch.cli import app
from pneulaunch.config import load_config
from pneulaunch.errors import ConfigError
from pneulaunch.studies.executor import evaluate, executing, open_executor

runner = CliRunner()


@pytest.fixture(scope="module")
def config():
    return load_config(None)


@pytest.fixture(scope="module")
def designs():
    return random_designs(240, seed=5)


def test_chunks_do_not_change_the_numbers(config, designs):
    whole = evaluate(config, designs)
    chunked = evaluate(config, designs, chunk=7)
    pd.testing.assert_frame_equal(whole, chunked)
    assert len(whole) == 240 and whole["outcome"].isin(["exited", "stalled", "failed", "invalid"]).all()


def test_the_dask_executor_equals_the_local_one(config, designs):
    local = evaluate(config, designs, chunk=60)
    seen = []
    with executing(config, "dask", workers=2) as ex:
        assert ex.workers == 2
        remote = evaluate(config, designs, ex, progress=lambda done, total: seen.append(done), chunk=60)
    pd.testing.assert_frame_equal(local, remote)  # bit for bit
    assert seen[0] == 0 and seen[-1] == 240 and len(seen) == 5


def test_bad_executors_are_one_line_errors():
    with pytest.raises(ConfigError, match="--executor: must be one of local, dask"):
        open_executor("ray")
    with pytest.raises(ConfigError, match="--workers: needs --executor dask"):
        open_executor("local", workers=2)
    with pytest.raises(ConfigError, match="--workers: only for the embedded LocalCluster"):
        open_executor("dask", "tcp://127.0.0.1:8786", workers=2)
    result = runner.invoke(
        app,
        ["sweep", "--vary", "tube.length=1:2:2", "--executor", "dask", "--scheduler", "tcp://127.0.0.1:9"],
    )
    assert result.exit_code == 2 and "--scheduler: cannot reach a dask scheduler" in result.output
