"""Vehicles (layer 2): parameters, descriptions, M, C, K, state space, cars, the builder.

:mod:`.params` (parameter sets), :mod:`.spec` (the generic description of a vehicle:
bodies, axles, links), :mod:`.mck` (direct ``M, C, K`` assembly), :mod:`.assembly`
(the python-control block interconnection), :mod:`.firstorder` (the first-order
form), :mod:`.base` (what every vehicle model shares), :mod:`.cars` (quarter and half
cars, the paper's model), :mod:`.fullcar`, :mod:`.builder` (any other vehicle) and
:mod:`.paramfile` (TOML parameter files). Imports the layers below: ``_base``,
``networks``, ``roads``.
"""
