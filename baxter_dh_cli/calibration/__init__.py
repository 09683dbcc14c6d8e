"""Kinematic calibration: a Chain and a measured log -> a corrected Chain and a report.

A stage beside ``model``: ``log`` (the measurements, checked), ``frames`` (a known measurement
frame or marker), ``errormodel`` (the parameters and the forward kinematics with their
corrections, with its analytic Jacobian), ``identify`` (which parameters the data determine,
the fit, the validation), ``report`` (the JSON block and the summary), ``urdf`` (the corrected
description). ``dh.solve`` and the exporters then run on the corrected Chain unchanged.
scipy is imported here only, and only when a fit runs.
"""
