"""Three dimensions: turns, circular orbits and wind.

* :mod:`~towcable.spatial.path` — the aircraft's path and the wind over time (inputs);
* :mod:`~towcable.spatial.multi` — the 3-D lumped-mass cable in the heading frame;
* :mod:`~towcable.spatial.orbit` — the steady circular tow (relative equilibrium), exactly;
* :mod:`~towcable.spatial.pendulum` — the simple model as a spherical pendulum;
* :mod:`~towcable.spatial.matching` — the paper's matching carried to the orbit;
* :mod:`~towcable.spatial.study` — into and out of a turn, and the figures' data.
"""
