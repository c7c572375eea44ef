"""Output: figures, reports, files and hand-over formats; nothing here simulates.

* ``plotting`` (plane) and ``plotting_3d`` (turning): figures from results;
  ``fidelity_plots``: Bode, error and envelope figures of ``towcable fidelity``;
  ``animate``: the cable animation;
* ``report``: the case study's files; ``control_files``: the control study's;
  ``plan_files``: a plan's;
* ``export`` (NetCDF, MoorDyn), ``crosscheck`` (MoorDyn runs), ``fmu`` (FMI 2.0 FMUs, with
  the C wrapper in ``fmi/``; ``fmu_code``: the simple models' C code and layout;
  ``fmu_linear``: the reduced cable's equations).
"""
