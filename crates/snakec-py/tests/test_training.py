"""snakec.train and snakec.evaluate(policy=...): the same run folder as the CLI, byte
for byte; resume continues exactly; bad settings raise the exceptions Python users
expect."""

import pytest
from conftest import DESIGNS, ROOT, run_cli

import snakec

QUICK = """batch = 32
warmup = 32
updates_per_epoch = 5
checkpoint_every = 2

[env]
elements = 32
steps_per_period = 20
time_limit = "10 s"
"""

FILES = ("log.csv", "checkpoint.safetensors", "policy.safetensors", "curves.svg", "config.toml")


def _read(folder):
    return {f: (folder / f).read_bytes() for f in FILES}


def test_train_writes_the_clis_run_folder(tmp_path):
    cfg = tmp_path / "quick.toml"
    cfg.write_text(QUICK)
    run = snakec.train(DESIGNS / "nav2023.toml", algo="ber", epochs=6, config=cfg, out=tmp_path / "py" / "run")
    assert run.epoch == 6
    assert list(run.log["epoch"]) == [1, 2, 3, 4, 5, 6]
    assert run.log["success"].dtype == bool
    # The CLI, the same settings and design path: the same bytes in every file.
    (tmp_path / "cli").mkdir()
    run_cli("train", DESIGNS / "nav2023.toml", "--algo", "ber", "--epochs", "6", "--config", cfg, "-o", tmp_path / "cli" / "run", cwd=ROOT)
    py, cli = _read(tmp_path / "py" / "run"), _read(tmp_path / "cli" / "run")
    for f in FILES:
        assert py[f] == cli[f], f
    assert run.policy == py["policy.safetensors"]


def test_resume_continues_exactly(tmp_path):
    a, b = tmp_path / "a" / "run", tmp_path / "b" / "run"
    straight = snakec.train(algo="ddpg", epochs=6, config=QUICK, out=a)
    snakec.train(algo="ddpg", epochs=3, config=QUICK, out=b)
    resumed = snakec.train(out=b, resume=True, epochs=6)
    assert resumed.epoch == 6
    assert _read(a) == _read(b)
    assert straight.policy == resumed.policy
    with pytest.raises(ValueError, match="already holds a run"):
        snakec.train(epochs=2, config=QUICK, out=a)
    with pytest.raises(ValueError, match="only the epochs and the checkpoint interval"):
        snakec.train(out=a, resume=True, algo="ppo")


def test_a_trained_policy_is_evaluated_like_any_controller(tmp_path):
    snakec.train(algo="ppo", epochs=2, config=QUICK, out=tmp_path / "run")
    ev = snakec.evaluate(policy=tmp_path / "run", targets=2, seeds=(0,))
    assert set(ev.scores) == {"policy"}
    assert ev.scores["policy"]["episodes"] == 2
    with pytest.raises(ValueError, match="needs policy="):
        snakec.evaluate(controllers=("policy",), targets=1, seeds=(0,))


def test_bad_settings_raise(tmp_path):
    with pytest.raises(ValueError, match="algo"):
        snakec.train(algo="sac", epochs=1, config=QUICK)
    with pytest.raises(ValueError, match="`epochs` must be at least 1"):
        snakec.train(epochs=0, config=QUICK)
    with pytest.raises(ValueError, match="hiden"):
        snakec.train(config="[ddpg]\nhiden = [64]\n")
    with pytest.raises(TypeError):
        snakec.train(algo=3)
    with pytest.raises(snakec.DesignError):
        snakec.train(snakec.loads("[design]\nname = 1\n"), epochs=1, config=QUICK)
    with pytest.raises(ValueError, match="navigation needs a planar design"):
        snakec.train(DESIGNS / "spiral6.toml", epochs=1, config=QUICK)
    assert not list(tmp_path.iterdir()), "nothing is written"


def _numpy_safetensors(data: bytes):
    """A safetensors file read with NumPy alone: an 8-byte header length, a JSON header,
    then the tensors (the layout its format page documents)."""
    import json

    import numpy as np

    n = int.from_bytes(data[:8], "little")
    header = json.loads(data[8 : 8 + n])
    meta = header.pop("__metadata__", {})
    body = data[8 + n :]
    tensors = {}
    for name, t in header.items():
        assert t["dtype"] == "F64"
        lo, hi = t["data_offsets"]
        tensors[name] = np.frombuffer(body[lo:hi], dtype="<f8").reshape(t["shape"])
    return tensors, meta


def test_a_policy_file_runs_in_numpy(tmp_path):
    # The header's layout and activations are enough to act: PyTorch's Linear layout.
    import numpy as np

    run = snakec.train(algo="ddpg", epochs=3, config=QUICK, out=tmp_path / "run")
    tensors, meta = _numpy_safetensors(run.policy)
    assert meta["hidden_activation"] == "relu" and meta["output_activation"] == "tanh"
    layers = sorted({k.split(".")[1] for k in tensors if k.startswith("layers.")}, key=int)
    obs = np.array([0.1, 0.4, 0.3, 0.0, 0.0, 0.0, 0.0])
    x = obs
    for i, l in enumerate(layers):
        x = tensors[f"layers.{l}.weight"] @ x + tensors[f"layers.{l}.bias"]
        x = np.tanh(x) if i == len(layers) - 1 else np.maximum(x, 0.0)
    assert x.shape == (3,) and np.all(np.abs(x) <= 1.0)
    # PyTorch's nn.Linear layout: weight is (out, in); the default 64-64 network.
    assert [tensors[f"layers.{l}.weight"].shape for l in layers] == [(64, 7), (64, 64), (3, 64)]
    assert float(meta["max_bias_pa"]) > 0 and meta["algo"] == "DDPG"
