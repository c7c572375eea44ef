"""Analyses over many steady states or runs.

* ``branches``: branch diagrams of the orbit in turn radius, speed or length (turning);
  ``orbit_design``: the turn radius that puts the payload on a wanted orbit;
  ``orbit_report``: a circle's orbits with their stability;
* ``gusts``: the simple models' linear gust prediction and one seed's gust statistics;
* ``spectral_gusts``: the linearised models' gust response in closed form (straight tows);
* ``fidelity``: every model's frequency response against the cable's, relative errors and
  nu-gaps (plane and orbit); ``envelope``: the nu-gaps over speed x length (x radius);
  ``certificate_envelope``: each fixed tip-height design's certificate over speed x length;
* ``gust_calibration``: the calibration's fits to the cable's slowest modes and gust
  response (the swing-damping schedule, the gust terms);
* ``batch``: many plane single-link runs in one compiled call.
"""
