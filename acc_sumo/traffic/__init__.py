"""The traffic block of Fig. 1: SUMO (only :mod:`.sumo` imports libsumo and TraCI) and its road."""
