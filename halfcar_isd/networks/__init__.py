"""Suspension networks (layer 1): elements, the one-port algebra, layouts, realisation.

:mod:`.elements` (springs, dampers, inerters, tires), :mod:`.oneport` (series and
parallel connection, admittances), :mod:`.layouts` (the catalogue) and :mod:`.foster`
(a strut's state-space block). Imports only :mod:`halfcar_isd._base`.
"""
