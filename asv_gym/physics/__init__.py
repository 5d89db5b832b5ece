"""Physics of the kayak ASV, apart from any env code: parameters, kinematics (eqs. 2-4),
kinetics (eqs. 1, 5-9), waves (eq. 10), sea states and the batched compiled simulator."""

from .kinematics import euler_rate_matrix_array, rotation_matrix
from .params import KayakParams
from .sea import SEA_STATE_NAMES, SEA_STATES, WAVE_MODELS, SeaRealisation, SeaState, get_sea_state, sample_sea
from .simulator import STATUS_CAPSIZE, STATUS_NAMES, STATUS_NONFINITE, STATUS_OK, STATUS_PITCH, BatchSimulator

__all__ = ["KayakParams", "BatchSimulator", "WAVE_MODELS", "SeaState", "SeaRealisation", "SEA_STATES",
           "SEA_STATE_NAMES", "get_sea_state", "sample_sea", "rotation_matrix", "euler_rate_matrix_array", "STATUS_OK",
           "STATUS_NONFINITE", "STATUS_CAPSIZE", "STATUS_PITCH", "STATUS_NAMES"]
