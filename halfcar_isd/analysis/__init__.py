"""Analyses of a vehicle model (layer 3): frequency responses, modes, maps, road responses.

- frequency domain: FRFs, admittance matrices and exact FRF peaks (:mod:`.frequency`),
  the peak engine behind them (:mod:`.peaks`, :mod:`.peakmodal`, :mod:`.peakdirect`,
  :mod:`.peakexact`, :mod:`.exactmodes`, :mod:`.lowfreq`), modes (:mod:`.modal`),
  response maps (:mod:`.sweep`, :mod:`.grid`, :mod:`.mapfile`);
- road responses: road inputs of a system (:mod:`.roadinput`), time responses
  (:mod:`.response`, :mod:`.nonlinear`), ISO 2631 weighting (:mod:`.weighting`),
  exact stochastic RMS (:mod:`.stochastic` and its ``stochastic_*`` parts), batched RMS
  (:mod:`.rmsmap`), comparisons (:mod:`.comparison`);
- plots (:mod:`.plot`).

Imports the layers below: ``_base``, ``distributed``, ``networks``, ``roads``,
``vehicles``.
"""
