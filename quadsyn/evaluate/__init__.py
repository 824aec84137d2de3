"""Scoring of closed-loop runs, shared by the stages (which write the numbers into
``metrics.json``) and the reports (which draw and explain them).

- :mod:`.metrics`: the metrics of one run (errors, constraint violations, diagnostics, chattering);
- :mod:`.windows`: the evaluation windows a reference defines (transient and steady state);
- :mod:`.trace_errors`: the errors of an error trace alone (the logged flight, the seen pose);
- :mod:`.sweep_stats`: the statistics of a Monte Carlo sweep and the calibration of a logged
  flight against its band;
- :mod:`.replay_band`: the band of error traces and spectra a replayed flight is drawn against.
"""
