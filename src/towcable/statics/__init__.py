"""Steady states: the plane static shape, equilibria, the circular orbit, continuation.

* ``shape``: the exact discrete static shape of the towed cable (plane); ``equilibria``:
  the steady tow of every plane model (eqs. 7-8); ``roots``: a bracketing root finder;
  ``trim``: the tow aircraft trimmed at a steady tow or orbit, with the cable's pull;
* ``orbit``: the steady circular orbit of the 3-D cable (turning); ``continuation``: the
  one pseudo-arclength predictor-corrector (the orbit and the branch diagrams use it).
"""
