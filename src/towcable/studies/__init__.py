"""The runs behind the commands: each study flies its designs and returns their results.

* ``case_study``: the paper's case study (plane); ``control``: the tip-height control
  study (plane); ``orbit_hold``: the orbit-holding study (turning); ``plan``: a plane plan
  flown; ``turn_plan``: a turn plan flown (turning).
"""
