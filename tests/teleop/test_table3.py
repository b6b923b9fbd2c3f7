"""Table III scoring: the virtual user's exact angles succeed at every task; a hand stuck at rest
lifts nothing and makes no fist; the Markdown table reports what was scored."""

import numpy as np
import pytest

pytest.importorskip("mujoco")
pytest.importorskip("torch")

from hil_sim.scenarios import ATTEMPT  # noqa: E402 (imported after the importorskip/sys.path line above)
from telefmg.hand.poses import GESTURES, GRASPS, REST_POSE  # noqa: E402 (imported after the importorskip/sys.path line above)
from teleop.retarget import load_hand  # noqa: E402 (imported after the importorskip/sys.path line above)
from teleop.table3 import attempt_session, markdown_table3  # noqa: E402 (imported after the importorskip/sys.path line above)
from teleop.taskeval import score_attempts  # noqa: E402 (imported after the importorskip/sys.path line above)
from teleop.taskworld import task_worlds  # noqa: E402 (imported after the importorskip/sys.path line above)

pytestmark = pytest.mark.emulator  # drives the emulator itself (its ports, faults or truth)

HAND = load_hand("allegro")


@pytest.fixture(scope="module")
def setup():
    return task_worlds(HAND), attempt_session("train", 1, seed=3)


def test_one_round_has_one_attempt_per_task(setup):
    worlds, (t, x, truth, scenario) = setup
    assert x.shape[1:] == (4, 7) and len(t) == len(truth)
    res = score_attempts(t, truth, truth, scenario.segments, HAND, worlds, ATTEMPT)
    assert {k: len(v) for k, v in res.items()} == {k: 1 for k in list(GESTURES) + list(GRASPS)}


def test_the_users_exact_angles_succeed_at_every_task_but_the_pinch(setup):
    """The pinch on the real Allegro's round fingertips is the harness's one task below its ceiling
    (about 3 in 4 with the attempts' 4 deg variation, docs/TABLE3.md): this round's pinch may drop."""
    worlds, (t, _, truth, scenario) = setup
    res = score_attempts(t, truth, truth, scenario.segments, HAND, worlds, ATTEMPT)
    assert all(v == [True] for k, v in res.items() if k != "pinch"), res


def test_a_hand_stuck_at_rest_fails_every_grasp_and_the_fist(setup):
    worlds, (t, _, truth, scenario) = setup
    stuck = np.repeat(REST_POSE[None], len(t), 0)
    res = score_attempts(t, stuck, truth, scenario.segments, HAND, worlds, ATTEMPT)
    assert not any(res[g][0] for g in GRASPS)
    assert res["close_hand"] == [False] and res["thumbs_up"] == [False]


def test_markdown_table_has_a_row_per_task_and_the_totals():
    table = {"train before": {k: {"success": 1, "attempts": 2} for k in list(GESTURES) + list(GRASPS)}}
    md = markdown_table3({"table": table, "angle_error_deg": {"train before": 4.2}})
    assert "| ball | 50% |" in md and "**all grasps** | **50%**" in md and "4.20" in md
    assert len(md.strip().splitlines()) == 2 + 10 + 2 + 1


def test_a_run_that_ends_mid_attempt_scores_what_it_covers(setup):
    worlds, (t, _, truth, scenario) = setup
    cut = scenario.segments[3][0] + 2.0  # two seconds into index point, the third task
    keep = t < cut
    res = score_attempts(t[keep], truth[keep], truth[keep], scenario.segments, HAND, worlds, ATTEMPT)
    assert list(res) == ["open_hand", "close_hand", "index_point"]  # thumbs-up never started
    assert res["open_hand"] == [True] and res["index_point"] == [False]


@pytest.mark.slow
def test_a_multi_user_model_gets_zero_shot_calibrated_and_fine_tuned_columns_per_new_user(setup):
    """The new-user columns run in one donning: prompts, protocol, then one attempt at every task."""
    from model_export.registry import shipped_checkpoint
    from model_export.trained import TrainedModel
    from teleop.table3 import emulated_session, success_rates
    from teleop.table3_new_users import new_user_columns

    worlds, _ = setup
    model = TrainedModel.load(shipped_checkpoint())  # stands in for a multi-user model
    cols = new_user_columns(
        "user1",
        3,
        model,
        HAND,
        worlds,
        1,
        emulated_session,
        success_rates,
        ATTEMPT,
        print,
        {"calibration": {"steps": 20}, "recipe": {"epochs": 1}},  # the plumbing, not the full effort
    )
    assert set(cols) == {"user1 zero-shot", "user1 calibrated", "user1 fine-tuned"}
    for rates, err in cols.values():
        assert {k: v["attempts"] for k, v in rates.items()} == {k: 1 for k in list(GESTURES) + list(GRASPS)}
        assert 0 < err < 40


@pytest.mark.slow
def test_on_device_each_model_gets_the_bands_own_column_scored_the_same_way():
    """`table3 --on-device`: the model's blob run by the firmware core on the same frames, scored by
    the same rules; its angles stay within the int8 blob's error of the host's (0.5 deg at most)."""
    from model_export.registry import shipped_checkpoint
    from model_export.trained import TrainedModel
    from teleop.table3 import run_table3, success_pct

    res = run_table3(TrainedModel.load(shipped_checkpoint()), users=("train",), attempts=1, seed=3, on_device=True)
    table, err = res["table"], res["angle_error_deg"]
    assert set(table) == {"train before", "train before on band", "exact angles"}
    assert {k: v["attempts"] for k, v in table["train before on band"].items()} == {
        k: 1 for k in list(GESTURES) + list(GRASPS)
    }
    assert abs(err["train before on band"] - err["train before"]) < 0.1 < err["train before"]
    gap = success_pct(table["train before on band"]) - success_pct(table["train before"])
    assert res["on_device_gap_points"] == {"columns": {"train before": round(gap, 2)}, "mean": round(gap, 2)}
    md = markdown_table3(res)
    assert "| train before on band |" in md.splitlines()[0] and "On the band minus on the host" in md
