"""Figures of the paper drawn from this package's models and results (matplotlib, Agg backend).

One module per block: ``fuzzy`` draws the scheduler's membership functions (paper Fig. 3) and its
output surfaces (paper Fig. 4).
"""
