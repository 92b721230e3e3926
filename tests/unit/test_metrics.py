"""Progress metric of eq. 24: clip(1 - e/e0, 0, 1) over the final 25% of the episode, 0 on collision."""
import pytest
import torch

from torch_proxpi.tasks.metrics import progress


def test_reaching_and_holding_the_goal_scores_one():
    errors = torch.tensor([[2.0, 1.0, 0.0, 0.0]])
    assert progress(errors, torch.tensor([2.0]), torch.tensor([False])).item() == pytest.approx(1.0)


def test_only_the_final_quarter_counts_and_is_averaged():
    # N = 8: the last ceil(8 / 4) = 2 steps count; the early zero error is ignored.
    errors = torch.tensor([[0.0, 0.0, 4.0, 4.0, 4.0, 4.0, 1.0, 3.0]])
    p = progress(errors, torch.tensor([4.0]), torch.tensor([False]))
    assert p.item() == pytest.approx(((1 - 1 / 4) + (1 - 3 / 4)) / 2)


def test_moving_away_from_the_goal_is_clipped_to_zero():
    errors = torch.tensor([[3.0, 5.0, 6.0, 8.0]])
    assert progress(errors, torch.tensor([2.0]), torch.tensor([False])).item() == 0.0


def test_any_collision_scores_zero_per_episode():
    errors = torch.zeros(2, 4)
    p = progress(errors, torch.ones(2), torch.tensor([True, False]))
    assert p.tolist() == [0.0, 1.0]


def test_short_episode_uses_at_least_its_last_step():
    p = progress(torch.tensor([[0.5]]), torch.tensor([1.0]), torch.tensor([False]))
    assert p.item() == pytest.approx(0.5)


@pytest.mark.parametrize("errors, initial, collided, match", [
    (torch.zeros(3), torch.ones(3), torch.zeros(3, dtype=torch.bool), "error_history"),
    (torch.zeros(2, 4), torch.ones(3), torch.zeros(2, dtype=torch.bool), r"initial_error: expected shape \[B=2\], got \[3\]"),
    (torch.zeros(2, 4), torch.ones(2), torch.zeros(3, dtype=torch.bool), "collided"),
    (torch.zeros(2, 4), torch.tensor([1.0, 0.0]), torch.zeros(2, dtype=torch.bool), "e_p"),
])
def test_bad_input_is_named(errors, initial, collided, match):
    with pytest.raises(ValueError, match=match):
        progress(errors, initial, collided)
