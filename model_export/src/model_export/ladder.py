"""The generalisation ladder: every model's error on harder and harder splits of the same recordings,
so that what a new donning costs, and what adaptation wins back, is measured rather than assumed.

Rows (each score is the mean absolute error in the labels' unit, metric.py: degrees for joint angles;
mean and s.d. over the scored donnings):
- `random`: a random 30 % of the training donnings' frames held out (their inputs seen, their labels
  not): neighbouring frames are near-copies, so this is the optimistic figure papers often report;
- `temporal`: the last 30 % of each training donning, trained on the first 70 %;
- `new_donning`: the last 30 % of donnings never trained on (the same user, the band put on anew);
- `new_user`: the last 30 % of other users' donnings.
The gap between `temporal` and `new_donning` is what adaptation to a donning can win at most; the
oracle (the best plain model also trained on the test donnings' labelled first 70 %) measures how much
of it labels would buy. Adapted models (donning.py) read only each donning's unlabeled first minute;
the one reported as chosen is the best on the validation donnings, never on the test ones."""

from __future__ import annotations

import dataclasses
import json
import time
from pathlib import Path

import numpy as np

from telefmg.inference.adaptations import adaptation

from .classical import CLASSICAL
from .classical import fit as fit_classical
from .config import TrainConfig
from .data import Session
from .donning import standardise_sessions
from .evaluate import WARMUP, stats_tests
from .ladder_kinds import ADAPTED, PLAIN, display
from .metric import error_unit, key
from .trained import TrainedModel

__all__ = ["run_ladder", "ROWS", "PLAIN", "ADAPTED", "FIGURES"]

ROWS = ("random", "temporal", "new_donning", "new_user")
TEST_SHARE = 0.3
FIGURES = (
    "donning_oracle_gap_percent",
    "donning_gap_closed_percent",
    "donning_adapt_cut_percent",
    "new_user_adapt_ratio_single_user",
    "ladder_temporal_to_new_donning_gap_percent",
)


@dataclasses.dataclass
class Scored:
    """A session to predict whole and the frames of it that are scored."""

    session: Session
    frames: np.ndarray  # bool (T,)


def _head_tail(s: Session, share: float = TEST_SHARE) -> tuple[Session, Scored]:
    cut = int(round(len(s) * (1 - share)))
    head = dataclasses.replace(s, x=s.x[:cut], y=s.y[:cut], t_s=None if s.t_s is None else s.t_s[:cut])
    frames = np.zeros(len(s), bool)
    frames[cut:] = True
    return head, Scored(s, frames)


def _random_split(s: Session, rng: np.random.Generator, share: float = TEST_SHARE) -> tuple[Session, Scored]:
    held = rng.random(len(s)) < share
    held[:WARMUP] = False
    y = s.y.copy()
    y[held] = np.nan  # the trainer skips NaN labels; the inputs stay, as a random frame split has them
    return dataclasses.replace(s, y=y), Scored(s, held)


def _labelled_only(sessions: list[Session]) -> list[Session]:
    """The classical models fit frames, not sequences: the labelled frames of each session."""
    out = []
    for s in sessions:
        keep = np.isfinite(s.y).all(1)
        out.append(dataclasses.replace(s, x=s.x[keep], y=s.y[keep], t_s=None))
    return out


def _frame_errors(preds: list[np.ndarray], scored: list[Scored]) -> list[np.ndarray]:
    out = []
    for p, sc in zip(preds, scored, strict=True):
        frames = sc.frames.copy()
        frames[:WARMUP] = False
        out.append(np.abs(p - sc.session.y)[frames])
    return out


class Ladder:
    def __init__(self, train, val, test, new_users, tcfg: TrainConfig, log=print, progress=False) -> None:
        self.train, self.val, self.test, self.new_users = train, val, test, new_users
        self.tcfg, self.log, self.progress = tcfg, log, progress
        self.errors: dict[str, dict[str, list[np.ndarray]]] = {r: {} for r in ROWS}
        self.timings: dict[str, float] = {}
        self.models_dir: Path | None = None
        self.unit = error_unit([*train, *val, *test, *new_users])

    def _fit(self, kind: str, train: list[Session]):
        """A fitted model: a TrainedModel, or for a classical model its predictor (classical.fit), fitted
        once and reading each donning standardised when it adapts."""
        arch, _, adapt = kind.partition("+")
        if arch in CLASSICAL:
            if adapt and not adaptation(adapt).classical:
                raise ValueError(f"{kind}: a classical model adapts by donning normalisation only")
            seen = standardise_sessions if adapt else list
            predictor = fit_classical(arch, _labelled_only(seen(train)), self.tcfg.seed)
            return lambda sessions: predictor(seen(sessions))
        return TrainedModel.fit(arch, train, self.val, self.tcfg, progress=self.progress, adaptation=adapt or None)

    def _predict(self, fitted, sessions: list[Session]) -> list[np.ndarray]:
        if isinstance(fitted, TrainedModel):
            return [fitted.predict(s.x, s.rate_hz) for s in sessions]
        return fitted(sessions)

    def _score(self, row: str, kind: str, fitted, scored: list[Scored]) -> None:
        preds = self._predict(fitted, [sc.session for sc in scored])
        self.errors[row][kind] = _frame_errors(preds, scored)

    def run(self, kinds: tuple[str, ...], within: bool = True) -> None:
        """Every kind on the rows; within=False skips rows (a) and (b) (only new donnings and users)."""
        rng = np.random.default_rng(self.tcfg.seed)
        random_split = [_random_split(s, rng) for s in self.train]
        temporal = [_head_tail(s) for s in self.train]
        new_donning = [_head_tail(s)[1] for s in self.test]
        new_user = [_head_tail(s)[1] for s in self.new_users]
        self.val_scored = [_head_tail(s)[1] for s in self.val]
        self.val_errors: dict[str, float] = {}
        for kind in kinds:
            t0 = time.perf_counter()
            if within and "+" not in kind:  # adapted models are measured where adaptation matters: c and d
                for row, split in (("random", random_split), ("temporal", temporal)):
                    fitted = self._fit(kind, [a for a, _ in split])
                    self._score(row, kind, fitted, [b for _, b in split])
            fitted = self._fit(kind, self.train)
            if self.models_dir is not None and isinstance(fitted, TrainedModel):
                fitted.save(self.models_dir / f"{kind}.pt")  # the new-donning row's models, for later checks
            self._score("new_donning", kind, fitted, new_donning)
            if new_user:
                self._score("new_user", kind, fitted, new_user)
            val_err = _frame_errors(self._predict(fitted, [sc.session for sc in self.val_scored]), self.val_scored)
            self.val_errors[kind] = float(np.mean([e.mean() for e in val_err])) if val_err else float("nan")
            self.timings[kind] = time.perf_counter() - t0
            summary = ", ".join(f"{r} {self.mean(r, kind):.2f}" for r in ROWS if kind in self.errors[r])
            self.log(f"ladder: {kind}: {summary} {self.unit or 'label units'} ({self.timings[kind]:.0f} s)")

    def oracle(self, kind: str) -> float:
        """The plain `kind` trained also on each test donning's labelled first 70 %: its error on the
        same last 30 % the new-donning row scores."""
        heads, tails = zip(*(_head_tail(s) for s in self.test), strict=True)
        fitted = self._fit(kind, [*self.train, *heads])
        errs = _frame_errors(self._predict(fitted, [t.session for t in tails]), list(tails))
        self.errors.setdefault("oracle", {})[kind] = errs
        return float(np.mean([e.mean() for e in errs]))

    def mean(self, row: str, kind: str) -> float:
        return float(np.mean([e.mean() for e in self.errors[row][kind]]))

    def sd(self, row: str, kind: str) -> float:
        return float(np.std([e.mean() for e in self.errors[row][kind]]))


def _tukey(errs: dict[str, list[np.ndarray]], unit: str) -> dict:
    if len(errs) < 2:
        return {}
    return stats_tests({k: np.concatenate(v) for k, v in errs.items()}, unit=unit)


def run_ladder(
    train: list[Session],
    val: list[Session],
    test: list[Session],
    new_users: list[Session],
    tcfg: TrainConfig,
    out: str | Path,
    kinds: tuple[str, ...] = (*PLAIN, *ADAPTED),
    log=print,
    progress: bool = False,
) -> dict:
    """Runs every model on every row, the oracle and the figures; writes ladder.json and ladder.md."""
    t_start = time.perf_counter()
    lad = Ladder(train, val, test, new_users, tcfg, log, progress)
    lad.models_dir = Path(out) / "models"
    lad.models_dir.mkdir(parents=True, exist_ok=True)
    lad.run(kinds)
    plain = [k for k in kinds if "+" not in k]
    adapted = [k for k in kinds if "+" in k]
    best_plain = min(plain, key=lambda k: lad.mean("new_donning", k))
    oracle = lad.oracle(best_plain)
    u = key(lad.unit)
    log(f"ladder: oracle ({best_plain} also trained on the test donnings' first 70 %): {oracle:.2f} {lad.unit}")
    result: dict = {
        "unit": lad.unit,
        "rows": {
            row: {
                k: {f"mean_{u}": lad.mean(row, k), f"sd_{u}": lad.sd(row, k), "donnings": len(v)} for k, v in e.items()
            }
            for row, e in lad.errors.items()
        },
        "tests": {row: _tukey(e, lad.unit) for row, e in lad.errors.items() if row in ROWS},
        f"validation_{u}": lad.val_errors,
        "best_plain": best_plain,
        f"oracle_{u}": oracle,
        "timings_s": lad.timings,
        "donnings": {"train": len(train), "validation": len(val), "test": len(test), "new_users": len(new_users)},
        "train_config": tcfg.as_dict(),
    }
    e_plain = lad.mean("new_donning", best_plain)
    best_temporal = min(plain, key=lambda k: lad.mean("temporal", k))
    result["ladder_temporal_to_new_donning_gap_percent"] = 100 * (
        1 - lad.mean("temporal", best_temporal) / lad.mean("new_donning", best_plain)
    )
    result["donning_oracle_gap_percent"] = 100 * (1 - oracle / e_plain)
    if adapted:
        chosen = min(adapted, key=lambda k: lad.val_errors[k])  # by the validation donnings only
        e_adapt = lad.mean("new_donning", chosen)
        result["chosen_adapted"] = chosen
        result["donning_adapt_cut_percent"] = 100 * (1 - e_adapt / e_plain)
        result["donning_gap_closed_percent"] = 100 * (e_plain - e_adapt) / max(e_plain - oracle, 1e-9)
        if new_users:
            result["new_user_adapt_ratio_single_user"] = lad.mean("new_user", chosen) / e_adapt
    result["seconds"] = time.perf_counter() - t_start
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "ladder.json").write_text(json.dumps(result, indent=1))
    (out / "ladder.md").write_text(markdown(result))
    return result


def markdown(result: dict) -> str:
    rows, unit = result["rows"], result.get("unit", "deg")
    u = key(unit)
    kinds = list(dict.fromkeys(k for r in ROWS for k in rows.get(r, {})))
    head = "| model | " + " | ".join(ROWS) + " |"
    lines = [head, "|---" * (len(ROWS) + 1) + "|"]
    for k in kinds:
        cells = [
            f"{rows[r][k][f'mean_{u}']:.2f} ± {rows[r][k][f'sd_{u}']:.2f}" if k in rows.get(r, {}) else "-"
            for r in ROWS
        ]
        lines.append(f"| {display(k)} | " + " | ".join(cells) + " |")
    b = result["best_plain"]
    lines.append(f"| oracle ({display(b)} + test donnings' first 70 %) | - | - | {result[f'oracle_{u}']:.2f} | - |")
    shown = unit or "each label's own unit"
    lines += ["", f"Mean absolute error ({shown}), mean ± s.d. over the scored donnings (the last 30 % of each)."]
    for row in ROWS:
        tk = result["tests"].get(row, {}).get("tukey", [])
        best = min(rows[row], key=lambda k: rows[row][k][f"mean_{u}"]) if rows.get(row) else None
        if best is None:
            continue
        ties = [t["b"] if t["a"] == best else t["a"] for t in tk if best in (t["a"], t["b"]) and t["p"] >= 0.05]
        lines.append(
            f"- {row}: best {display(best)}"
            + (f"; not told apart from it by Tukey's HSD (p >= 0.05): {', '.join(ties)}" if ties else "")
        )
    for k in FIGURES:
        if k in result:
            lines.append(f"- {k}: {result[k]:.2f}")
    if "chosen_adapted" in result:
        lines.append(f"- adapted model chosen on the validation donnings: {display(result['chosen_adapted'])}")
    return "\n".join(lines) + "\n"
