"""Figures of the paper drawn from this package's models and results (matplotlib, Agg backend).

One module per block: ``fuzzy`` draws the scheduler's membership functions (paper Fig. 3) and its
output surfaces (paper Fig. 4); ``lower_loop`` the closed lower loop's step responses before and
after the anti-windup's transit condition (issue 14).
"""
