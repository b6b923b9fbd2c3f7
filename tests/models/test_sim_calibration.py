"""`python -m research.sim_calibration`: the bisection toward the paper's FC-NN error, on a stand-in for the
minute-long record-and-train step."""

import json

import pytest

from research import sim_calibration
from research.sim_calibration import PAPER_FCNN_DEG, PaperProtocol, calibrate


def _fake(error_at):
    tried = []

    def fcnn_error(severity, p, workdir, log=print):
        tried.append(severity)
        return {
            "severity": severity,
            "fcnn_deg": error_at(severity),
            "glove_label_error_deg": 2.0,
            "parameters": {"severity": severity},
        }

    return fcnn_error, tried


def test_bisection_lands_on_the_severity_that_gives_the_papers_error(monkeypatch, tmp_path):
    fake, tried = _fake(lambda s: 6.0 + 8.0 * s)  # 13.3 deg at s = 0.9125
    monkeypatch.setattr(sim_calibration, "fcnn_error", fake)
    res = calibrate(PaperProtocol(), tmp_path / "cal.json", iterations=8, log=lambda m: None)
    assert tried[0] == 1.0
    assert res["severity"] == pytest.approx(0.9125, abs=0.04)
    assert abs(res["fcnn_deg"] - PAPER_FCNN_DEG) < 0.3 and res["within_paper_range"]
    saved = json.loads((tmp_path / "cal.json").read_text())
    assert saved["severity"] == res["severity"] and saved["parameters"] == {"severity": res["severity"]}
    assert all("parameters" not in t for t in saved["tried"])


def test_an_emulator_too_easy_even_at_full_severity_is_reported_not_hidden(monkeypatch, tmp_path):
    fake, tried = _fake(lambda s: 6.0 + 5.0 * s)  # 11 deg at most
    monkeypatch.setattr(sim_calibration, "fcnn_error", fake)
    res = calibrate(PaperProtocol(), tmp_path / "cal.json", log=lambda m: None)
    assert tried == [1.0] and res["severity"] == 1.0 and not res["within_paper_range"]
