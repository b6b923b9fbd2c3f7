"""`python -m research.study`: variants trained side by side on one split, each scored per held-out session
against the first."""

import json

import numpy as np

from model_export.config import TrainConfig
from model_export.data import Normalizer, Session
from research import study


def _sessions(n, rng):
    out = []
    for i in range(n):
        x = rng.gamma(2.0, 50.0, size=(300, 4, 7)).astype(np.float32)
        y = (x.reshape(300, -1)[:, :10] * 0.2 + rng.normal(0, 1, (300, 10))).astype(np.float32)
        out.append(Session(f"s{i}", "u", x, y))
    return out


def test_a_study_scores_every_variant_on_the_same_sessions_and_pairs_them(monkeypatch, tmp_path):
    rng = np.random.default_rng(0)
    train, test = _sessions(3, rng), _sessions(2, rng)
    variants = {
        "FC-NN": ("fcnn", {"fc_layers": 2, "fc_hidden": 32}, {}),
        "FC-NN, physics": ("fcnn", {"fc_layers": 2, "fc_hidden": 32}, {"augment": study.PHYSICS.as_dict()}),
        "mean": ("mean", {}, {}),
    }
    monkeypatch.setitem(study.STUDIES, "tiny", variants)
    tcfg = TrainConfig(epochs=2, max_steps_per_epoch=5)
    md = study.run_study(
        "tiny", train, test, Normalizer.fit(train), tcfg, str(tmp_path), progress=False, log=lambda s: None
    )
    report = json.loads((tmp_path / "study_tiny.json").read_text())
    rows = report["variants"]
    assert list(rows) == list(variants) and report["test_sessions"] == 2
    assert rows["FC-NN"]["change_percent_mean"] == 0.0
    for r in rows.values():
        assert len(r["per_session_deg"]) == 2 and np.isfinite(r["mean_deg"])
    assert rows["mean"]["epochs"] == 0 and "| mean |" in md
    assert rows["FC-NN"]["mean_deg"] < rows["mean"]["mean_deg"]  # the data has signal, the network finds it


def test_building_the_cli_does_not_import_torch():
    import subprocess
    import sys

    probe = "import sys, telefmg.cli; telefmg.cli.build_parser(); print('torch' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True).stdout.strip() == "False"
