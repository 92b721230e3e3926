"""Learned priors: observations -> prior control sequences U_p [B, T, nu]."""
