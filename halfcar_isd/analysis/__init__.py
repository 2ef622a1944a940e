"""Analyses of a vehicle model (layer 3): frequency responses, modes, maps, road responses.

Low-frequency limits (:mod:`.lowfreq`), the exact peak engine (:mod:`.peaks`), FRFs
and admittance matrices (:mod:`.frequency`), modes (:mod:`.modal`), response maps
(:mod:`.sweep`, :mod:`.grid`, their files), time responses to roads (:mod:`.response`),
ISO 2631 weighting (:mod:`.weighting`), exact stochastic RMS (:mod:`.stochastic`),
RMS maps (:mod:`.rmsmap`), comparisons (:mod:`.comparison`) and plots (:mod:`.plot`).
Imports the layers below: ``_base``, ``distributed``, ``networks``, ``roads``,
``vehicles``.
"""
