"""Table III over seeds: each column's mean and spread over the seeds, the train user's weakest task,
the new users' before and guarded after, and the count of users who ended worse."""

from teleop.table3_seeds import seed_figures, seed_summary

TASKS = ("open_hand", "v_sign")


def _col(*successes, attempts=10):
    return {t: {"success": s, "attempts": attempts} for t, s in zip(TASKS, successes)}


def _seed(train, u1_before, u1_guarded, u2_before, u2_guarded, u2_after):
    return {
        "table": {
            "train before": _col(*train),
            "exact angles": _col(10, 10),
            "user1 before": _col(*u1_before),
            "user1 guarded": _col(*u1_guarded),
            "user2 before": _col(*u2_before),
            "user2 guarded": _col(*u2_guarded),
            "user2 after": _col(*u2_after),
        }
    }


def test_figures_are_means_over_seeds_with_the_spread_and_the_weakest_task():
    per_seed = {
        7: _seed((10, 2), (8, 4), (9, 4), (6, 6), (6, 5), (4, 4)),
        17: _seed((10, 6), (8, 6), (9, 6), (6, 6), (6, 6), (4, 4)),
    }
    summary = seed_summary(per_seed)
    assert summary["columns"]["train before"] == {"mean": 70.0, "sd": 10.0, "seeds": 2}
    assert summary["tasks"]["train before"] == {"open_hand": 100.0, "v_sign": 40.0}
    f = seed_figures(summary)
    assert f["table3_train_success_pct"] == 70.0 and f["table3_train_success_sd_points"] == 10.0
    assert f["table3_train_min_task_pct"] == 40.0
    assert f["table3_new_users_before_pct"] == (65.0 + 60.0) / 2
    assert f["table3_new_users_after_pct"] == (70.0 + 57.5) / 2
    assert f["table3_new_users_paper_after_pct"] == 40.0
    assert f["table3_worse_after_count"] == 1.0  # user2: 57.5 after against 60 before
    assert f["table3_exact_success_pct"] == 100.0
    assert not any("snapped" in k for k in f)  # no snapped columns, no snapped figures
