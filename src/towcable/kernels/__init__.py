"""Numba kernels: pure functions on floats and arrays, importing nothing above them.

Plane and 3-D side by side:

* ``single_link`` (eq. 4, plane) and ``spherical_pendulum`` (3-D): the simple model;
  ``single_link_solver``: its compiled DOPRI5 runs;
* ``multi_link`` (plane) and ``multi_link_3d`` (3-D): the lumped-mass cable;
  ``multi_link_numpy``: their complex-safe reference forms; ``drag``: the drag laws both
  share; ``gust_field``: a frozen gust field sampled at points of the air mass;
* ``aircraft``: the tow aircraft as a point mass in level flight (its trim);
* integrators: ``multi_link_solver`` (the cable as the integrators see it), ``trbdf2``
  (TR-BDF2), ``esdirk`` (ESDIRK 4(3)), ``step_control`` (shared step control),
  ``dense_output``, ``block_tridiagonal`` (the Newton matrix), ``multi_link_run`` (a whole
  plane run in one call), ``slack_events`` (slack located at the integrators' steps).
"""
