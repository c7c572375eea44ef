"""CasADi forms of the simple models (plans, MPC and FMUs share them).

* ``plane``: the single-link model's equations (eq. 4 is the kernel's own function);
* ``aircraft``: the tow aircraft on the plane model's link (thrust plans);
* ``pendulum_3d``: the spherical pendulum (turning), the kernel's own equations;
* ``rest``: one Newton for either model's state at rest (steady tow, steady orbit).
"""
