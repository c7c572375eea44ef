"""Analyses over many steady states or runs.

* ``branches``: branch diagrams of the orbit in turn radius, speed or length (turning);
  ``orbit_design``: the turn radius that puts the payload on a wanted orbit;
  ``orbit_report``: a circle's orbits with their stability;
* ``gusts``: the simple models' linear gust prediction and one seed's gust statistics;
* ``batch``: many plane single-link runs in one compiled call.
"""
