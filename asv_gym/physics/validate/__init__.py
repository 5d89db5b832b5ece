"""Validation of the time-domain model against its own frequency-domain data.

* ``rao.py``       regular-wave RAOs: the time-domain response fitted at the wave frequency
                   against RAO(w) = [-w^2 (M_RB + A(w)) + i w B(w) + C]^-1 X(w) from the BEM database
* ``yaw_walk.py``  the yaw of a hull at rest in beam seas against the wave amplitude
* ``variants.py``  one DOF's RAO ratio with one term of the model, the reference or the fit changed
                   at a time (the diagnosis of a mismatch)
* ``__main__.py``  ``python -m asv_gym.physics.validate rao | yaw-walk | variants``
"""
