"""Configs of the SAC prior training and evaluation apps (torch_proxpi.priors.train_sac / .evaluate_prior)."""
