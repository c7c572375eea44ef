"""The input language: a case's sections as immutable, validated data, and TOML.

* ``params`` (payload, cable, air, tow, drag law), ``maneuver`` (inputs over time as exact
  pieces, on ``piecewise``), ``sections`` (``[control]``, ``[plan]``), ``wind`` (the wind
  table), ``turbulence`` (the standards' forms and the seeded frozen field in the air
  mass), ``gust_box`` (its synthesis: isotropic spectra in closed form on a grid);
* ``path``: the aircraft's path (straight or turning) and the wind over time;
* ``profile`` (the inputs as exact pieces), ``case``
  (:class:`~towcable.case.case.Case`, Table 1), ``config`` (TOML in and out),
  ``constants`` (the floats the kernels take), ``names`` (the model names, once),
  ``errors`` (:class:`TowcableError` and the one-line wording of a bad key),
  ``console`` (the compiled libraries' console output, kept quiet).
"""
