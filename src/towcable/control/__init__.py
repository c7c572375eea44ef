"""Control on the towed-cable models: linearisation, stability, modes, controllers.

Plane and turning side by side:

* ``linear_model``: the linear model (A, B, C, D and the gusts' entry with their
  delays), shared by ``linearize`` (exact complex-step models at the steady tow, plane;
  ``scheduled``: the calibrated model's pieces; ``aircraft_plant``: the tow aircraft in
  the loop, ``aircraft_tow`` flies it) and ``turning`` (about the steady orbit in
  the turning frame; ``aircraft_turn`` flies the aircraft in a turn, ``aircraft_orbit``
  linearises it on a circle; ``autopilot``: its speed, circle and heading holds);
  ``state_space``: the calibrated model as a vector field;
  ``stability`` (an orbit's verdict) and ``modes`` (the cable's modes);
* ``frequency``: channel responses (control and gust inputs); ``gap``: Vinnicombe's
  nu-gap with its winding condition; ``margins``: the generalised stability margin
  b(P, K) and sampled plants on the continuous axis; ``certificate``: each tip-height
  design's controller as a linear system and its certificate on the cable;
  ``reduction``: balanced truncation with its bound;
* ``closed_loop``: any model flown under a sampled controller (plane and 3-D);
  ``aircraft_loop``: the aircraft plant under a controller of thrust and reel;
* ``lqr``: the tip-height LQR and the one controller factory (plane); ``observer``: the
  LQR with a Kalman filter on the reduced cable (plane); ``robust``: the tip-height
  loop-shaping design that maximises its stability margin (plane); ``orbit_hold``: the
  orbit-holding LQR (turning); ``mpc``: receding-horizon control on the CasADi model
  (``mpc_solver``: its NLP solver);
  ``mpc_linear``: its unconstrained equivalent, a linear controller, for its certificate.

python-control is imported only by the functions that return its objects.
"""
