"""The physical laws of the launcher, one topic per module.

Every function here is pure: SI floats in, SI floats out, no state, no I/O. The functions use
only scalar arithmetic and :mod:`math` so that the same source can later be compiled by numba
for the batch solver; the reference solver calls them directly. Each docstring states units in
brackets and cites the equation of the seed paper (Gao et al., "Modeling and Optimization of
Interior Ballistics within Pneumatic Underwater Launchers") or the textbook source it implements,
with the corrections of ``docs/physics.md``.
"""
