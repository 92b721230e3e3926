"""Conditional flow matching prior: the whole joint-position sequence U_p [T, 7] in one query."""
