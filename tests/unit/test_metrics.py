"""Progress metrics: components averaged over the final 25% of the episode, then clipped; 0 on collision."""
import pytest
import torch

from torch_proxpi.tasks.metrics import clipped_min, final_window_mean, progress


def test_reaching_and_holding_the_goal_scores_one():
    errors = torch.tensor([[2.0, 1.0, 0.0, 0.0]])
    assert progress(errors, torch.tensor([2.0]), torch.tensor([False])).item() == pytest.approx(1.0)


def test_only_the_final_quarter_counts_and_is_averaged():
    # N = 8: the last ceil(8 / 4) = 2 steps count; the early zero error is ignored.
    errors = torch.tensor([[0.0, 0.0, 4.0, 4.0, 4.0, 4.0, 1.0, 3.0]])
    p = progress(errors, torch.tensor([4.0]), torch.tensor([False]))
    assert p.item() == pytest.approx(((1 - 1 / 4) + (1 - 3 / 4)) / 2)


def test_averaging_comes_before_clipping():
    # Final window: errors 0 and 6 from e0 = 2, i.e. 1 - e/e0 = 1 and -2. Averaged then clipped: 0;
    # clipped per step then averaged it would be (1 + 0) / 2 = 0.5.
    errors = torch.tensor([[2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 0.0, 6.0]])
    assert progress(errors, torch.tensor([2.0]), torch.tensor([False])).item() == 0.0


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


def test_the_minimum_component_decides():
    assert clipped_min(torch.tensor([0.9, 1.4]), torch.tensor([0.5, 1.2])).tolist() == [0.5, 1.0]


def test_final_window_mean_keeps_trailing_axes():
    history = torch.arange(24.0).reshape(1, 8, 3)
    assert final_window_mean(history).tolist() == [[19.5, 20.5, 21.5]]


@pytest.mark.parametrize("errors, initial, collided, match", [
    (torch.zeros(3), torch.ones(3), torch.zeros(3, dtype=torch.bool), "e_p history"),
    (torch.zeros(2, 4), torch.ones(3), torch.zeros(2, dtype=torch.bool), r"initial e_p: expected shape \[B=2\], got \[3\]"),
    (torch.zeros(2, 4), torch.ones(2), torch.zeros(3, dtype=torch.bool), "collided"),
    (torch.zeros(2, 4), torch.tensor([1.0, 0.0]), torch.zeros(2, dtype=torch.bool), "initial error > 0"),
])
def test_bad_input_is_named(errors, initial, collided, match):
    with pytest.raises(ValueError, match=match):
        progress(errors, initial, collided)
