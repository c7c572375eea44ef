"""Control on the towed-cable models: linearisation, stability, modes, controllers.

Plane and turning side by side:

* ``linearize`` (exact complex-step models at the steady tow, plane) and ``turning``
  (about the steady orbit in the turning frame); ``state_space``: the calibrated model as
  a vector field; ``stability`` (an orbit's verdict) and ``modes`` (the cable's modes);
* ``closed_loop``: any model flown under a sampled controller (plane and 3-D);
* ``lqr``: the tip-height LQR and the one controller factory (plane); ``orbit_hold``: the
  orbit-holding LQR (turning); ``mpc``: receding-horizon control on the CasADi model.

python-control is imported only by the functions that return its objects.
"""
