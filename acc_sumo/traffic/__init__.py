"""The traffic block of Fig. 1: SUMO (the only package that imports libsumo) and its road."""
