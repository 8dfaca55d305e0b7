"""Vehicle–structure interaction: sprung-mass vehicles in unilateral wheel–rail contact.

Modules: :mod:`.vehicle_system` (structure + vehicle DOFs), :mod:`.contact` (the contact
solve of one stage), :mod:`.kernels` (the time-stepping loops, one per kernel family of
:mod:`railbridge.integrate`), :mod:`.stepping` (their driver: one passage), :mod:`.entry`
(the correction that lets vehicles enter the modelled track in static equilibrium) and
:mod:`.response` (contact forces, separations, comfort, the window).  The irregularity
profile the wheels follow is :mod:`railbridge.model.profile`.
"""
