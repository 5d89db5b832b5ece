"""The kayak's hull: geometry, hydrostatics and its hydrodynamic (BEM) database.

Files
-----
* ``geometry.py``     :class:`HullShape`, the parametric Ocean Kayak Prowler 13 class hull (4.1 m x 0.71 m,
  sit-on-top sections: flat-ish bottom, rounded chine, flared sides, deck), its closed mesh and its wetted
  surface below the waterline (open, no lid), generated in code.
* ``hydrostatics.py`` strip integration over the sections (independent of capytaine): draft, waterplane,
  centre of buoyancy, BM, GM, the 6x6 restoring matrix about the CG, the righting-arm curve GZ(phi)
  (0..180 deg, free to heave, trim fixed), the angle of vanishing stability and the heave immersion
  curve V(s).
* ``database.py``     :class:`HydroDatabase`, the contract read by the simulator: A(w), B(w), A(inf),
  excitation X(w, beta) and its Froude-Krylov part, restoring and hydrostatic curves; ``load_database``
  (validating, never unpickles), ``save_database`` (atomic), ``default_database()`` (the shipped file
  ``data/kayak_hydro.npz``, cached).
* ``build.py`` / ``__main__.py``  the capytaine build: ``python -m asv_gym.physics.hull build --out FILE``
  (needs the ``hydro`` extra); ``python -m asv_gym.physics.hull summary [FILE]`` prints a database.

Conventions (``database.py`` has the full statement)
----------------------------------------------------
Body frame x forward, y starboard, z down, origin and rotation centre at the CG; DOFs (surge, sway, heave,
roll, pitch, yaw). Heading beta: the direction the waves travel toward, from the body x axis, positive
toward starboard (0 following sea, pi head sea). Phase: for zeta(t) = a cos(w t + eps) at the body origin,
tau_i(t) = a |X_i| cos(w t + eps + arg X_i). capytaine's frame (y port, z up, exp(-i w t)) is converted at
build time with S = diag(1, -1, -1, 1, -1, -1) and a complex conjugate.
"""

from .database import DEFAULT_DATABASE_PATH, HydroDatabase, default_database, load_database, save_database
from .geometry import HullShape
from .hydrostatics import Hydrostatics, compute_hydrostatics, gz_curve, hull_sections

__all__ = ["DEFAULT_DATABASE_PATH", "HydroDatabase", "HullShape", "Hydrostatics", "compute_hydrostatics",
           "default_database", "gz_curve", "hull_sections", "load_database", "save_database"]
