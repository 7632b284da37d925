"""Sweeps on Ray: shards as tasks give the single-process sweep exactly, and a worker
killed mid-sweep is retried by Ray without changing the result."""

import os
import secrets
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest
import ray

import snakec
import snakec.ray
from conftest import DESIGNS

VARY = {"waveform.bend": "0deg..150deg:0.5deg", "spiral.twist": "1deg..30deg:0.5deg"}


def same(a, b):
    assert list(a.columns) == list(b.columns)
    for k in a.columns:
        np.testing.assert_array_equal(a.columns[k], b.columns[k], err_msg=k)
    assert (a.points, a.invalid, a.no_value) == (b.points, b.invalid, b.no_value)


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """A local two-CPU cluster started with `ray start`, as a user would start one,
    with Ray's token authentication (its default): the nodes and this driver share a
    fresh token through RAY_AUTH_TOKEN."""
    tmp = tmp_path_factory.mktemp("ray")
    ray_bin = os.path.join(os.path.dirname(sys.executable), "ray")
    os.environ["RAY_AUTH_TOKEN"] = secrets.token_hex(32)
    os.environ["RAY_USAGE_STATS_ENABLED"] = "0"
    env = dict(os.environ)
    port = "6391"
    started = subprocess.run(
        [ray_bin, "start", "--head", f"--port={port}", "--num-cpus=2", "--include-dashboard=false",
         "--object-store-memory=200000000", f"--temp-dir={tmp}", "--disable-usage-stats"],
        env=env, capture_output=True, text=True,
    )
    assert started.returncode == 0, started.stdout + started.stderr
    ray.init(address=f"127.0.0.1:{port}", log_to_driver=False)
    yield
    ray.shutdown()
    subprocess.run([ray_bin, "stop", "--force"], env=env, capture_output=True)


def test_ray_sweep_equals_the_single_process_sweep(cluster):
    want = snakec.sweep(DESIGNS / "spiral6.toml", vary=VARY, format="numpy")
    got = snakec.ray.sweep(DESIGNS / "spiral6.toml", vary=VARY, shards=7, format="numpy")
    same(got, want)
    # Refused points have no row either way.
    v = {"spiral.radius": "20mm..30mm:1mm"}
    same(snakec.ray.sweep(DESIGNS / "spiral6.toml", vary=v, shards=3, format="numpy"), snakec.sweep(DESIGNS / "spiral6.toml", vary=v, format="numpy"))


def test_a_bad_design_raises_before_any_task(cluster):
    with pytest.raises(snakec.DesignError):
        snakec.ray.sweep(DESIGNS / "spiral6.toml", vary=VARY, overrides={"waveform.period": "0 s"})


def _shard_pids() -> list[int]:
    out = subprocess.run(["pgrep", "-f", "ray::_shard"], capture_output=True, text=True).stdout
    return [int(p) for p in out.split()]


def test_a_killed_worker_is_retried_and_the_result_is_unchanged(cluster):
    """The arm's IK makes each point slow enough that the shards run for seconds; one
    worker is killed with SIGKILL while it computes a shard."""
    vary = {"poses.0.bend.0": "0deg..120deg:2deg", "poses.0.direction.0": "0deg..90deg:15deg"}
    want = snakec.sweep(DESIGNS / "arm2.toml", vary=vary, format="numpy")
    killed = []

    def killer():
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and not killed:
            pids = _shard_pids()
            if pids:
                time.sleep(0.3)  # let it get into its rows
                try:
                    os.kill(pids[0], signal.SIGKILL)
                    killed.append(pids[0])
                except ProcessLookupError:
                    pass
            time.sleep(0.05)

    t = threading.Thread(target=killer)
    t.start()
    got = snakec.ray.sweep(DESIGNS / "arm2.toml", vary=vary, shards=4, max_retries=3, format="numpy")
    t.join()
    assert killed, "no shard was running to kill: the sweep was too quick"
    same(got, want)
