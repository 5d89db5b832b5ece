"""Physics of the kayak ASV, apart from any env code.

The package is laid out so that each physical effect is found from folder and file names:

* ``params.py``      ``KayakParams``: every parameter with its source, and what follows from the
                     hydrodynamic database (added mass, radiation damping, restoring, GZ curve)
* ``kinematics.py``  the paper's eqs. 2-4 (rotation, Euler-rate matrix)
* ``dynamics.py``    the 6-DOF kinetics (eqs. 1, 5-7 in the standard marine form)
* ``thruster.py``    the vectored thruster: thrust law, eqs. 8-9, steering servo, thrust lag, faults
* ``hull/``          the hull's geometry, hydrostatics and BEM hydrodynamic database (capytaine)
* ``sea/``           spectra, sea states, the spectral and eq. 10 wave models, their loads, drift
* ``rng.py``         the kernels' per-vehicle random stream (SplitMix64, Box-Muller)
* ``simulator.py``   the batched compiled time stepping that joins them (numba)
* ``layout.py``      ``Layout``: a packed buffer's fields declared once (offsets, views)
* ``columns.py``     the simulator's per-vehicle columns, actuator state and actuator faults

Hull and sea are folders because each has several parts that a reader looks up separately
(a wave-body problem has a body side and a sea side); the kernel stays apart from both because
it only sequences them.
"""

from .kinematics import euler_rate_matrix_array, rotation_matrix
from .params import KayakParams
from .sea import SEA_STATE_NAMES, SEA_STATES, WAVE_MODELS, SeaRealisation, SeaState, get_sea_state, sample_sea
from .simulator import STATUS_CAPSIZE, STATUS_NAMES, STATUS_NONFINITE, STATUS_OK, STATUS_PITCH, BatchSimulator

__all__ = ["KayakParams", "BatchSimulator", "WAVE_MODELS", "SeaState", "SeaRealisation", "SEA_STATES",
           "SEA_STATE_NAMES", "get_sea_state", "sample_sea", "rotation_matrix", "euler_rate_matrix_array", "STATUS_OK",
           "STATUS_NONFINITE", "STATUS_CAPSIZE", "STATUS_PITCH", "STATUS_NAMES"]
