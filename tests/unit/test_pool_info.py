"""Pooling the records' per-problem info (prior_info, task_info) across seed blocks (no runs)."""
import pytest

from torch_proxpi.app.pool import pool_info


def block(seeds, **info):
    return {"seeds": seeds, "task_info": info}


def test_per_problem_lists_are_joined_in_block_order_and_shared_entries_kept():
    records = [block(2, fall_step=[-1, 40], falls={"joint_clearance": 0.03}),
               block(1, fall_step=[7], falls={"joint_clearance": 0.03})]
    assert pool_info(records, "task_info") == {"fall_step": [-1, 40, 7], "falls": {"joint_clearance": 0.03}}
    assert pool_info(records, "prior_info") is None


def test_blocks_that_disagree_on_a_shared_entry_are_refused_naming_it():
    records = [block(1, falls={"joint_clearance": 0.03}), block(1, falls={"joint_clearance": 0.07})]
    with pytest.raises(ValueError, match="task_info.falls"):
        pool_info(records, "task_info")
