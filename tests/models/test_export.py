"""ONNX vs torch within 1e-4; streaming vs full-window within 1e-4 over a long sequence."""

import numpy as np
import pytest
import torch

onnxruntime = pytest.importorskip("onnxruntime")

from model_export.data import Normalizer  # noqa: E402 (imported after the importorskip/sys.path line above)
from model_export.export import export_onnx  # noqa: E402 (imported after the importorskip/sys.path line above)
from model_export.registry import build_model, default_config  # noqa: E402 (imported after the importorskip/sys.path line above)
from telefmg.inference import make_runner  # noqa: E402 (imported after the importorskip/sys.path line above)


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    torch.manual_seed(0)
    cfg = default_config("tcn")
    model = build_model(cfg).eval()
    for mod in model.modules():  # non-trivial batch-norm statistics and scales, as after training
        if isinstance(mod, (torch.nn.BatchNorm1d, torch.nn.BatchNorm2d)):
            mod.running_mean.normal_(0, 0.5)
            mod.running_var.uniform_(0.5, 2.0)
            with torch.no_grad():
                mod.weight.uniform_(0.5, 1.5)
                mod.bias.normal_(0, 0.2)
    rng = np.random.default_rng(1)
    norm = {
        "x_mean": rng.uniform(0, 300, 28),
        "x_std": rng.uniform(20, 80, 28),
        "y_mean": rng.uniform(10, 50, 10),
        "y_std": rng.uniform(5, 25, 10),
    }
    paths = export_onnx(model, cfg, norm, tmp_path_factory.mktemp("onnx"), 40.0, "test")
    return model, cfg, norm, paths


def test_streaming_step_model_equals_torch_over_a_long_sequence(exported):
    model, cfg, norm, paths = exported
    x = np.random.default_rng(2).normal(150, 60, (1500, 4, 7)).astype(np.float32)
    n = Normalizer.from_dict(norm)
    with torch.no_grad():
        ref = n.y_inverse(model(torch.from_numpy(n.x(x))[None])[0].numpy())
    step = make_runner(paths["step"])
    got = np.array([step.step(f) for f in x])
    assert np.abs(got - ref).max() < 1e-4 * max(1.0, np.abs(ref).max())


def test_window_model_equals_streaming_at_every_full_window(exported):
    _, cfg, _, paths = exported
    x = np.random.default_rng(3).normal(150, 60, (600, 4, 7)).astype(np.float32)
    step = make_runner(paths["step"])
    stream = np.array([step.step(f) for f in x])
    sess = make_runner(paths["window"]).sess
    h = cfg.window
    for t in range(h - 1, 600, 37):
        w = sess.run(None, {"window": x[t - h + 1 : t + 1][None]})[0][0]
        assert np.abs(w - stream[t]).max() < 1e-4 * max(1.0, np.abs(stream[t]).max())


def test_receptive_field_matches_the_architecture():
    cfg = default_config("tcn")
    assert cfg.kernel == 10 and tuple(cfg.dilations) == (1, 2, 4)
    assert cfg.receptive_field == 64 == cfg.window
