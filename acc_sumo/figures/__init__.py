"""Figures of the paper drawn from this package's models and results (matplotlib, Agg backend).

One module per subject: ``fuzzy`` draws the scheduler's membership functions (paper Fig. 3) and
its output surfaces (paper Fig. 4); ``lower_loop`` the closed lower loop's step responses without
and with the anti-windup's transit condition; ``comparison`` the controllers compared in the
layout of Fig. 7-8; ``fusion`` the fused target against each sensor (Fig. 10-11); ``calibration``
the relaxation calibration; ``batch`` the distributions of a batch of runs; ``style`` and
``labels`` what they share.
"""
