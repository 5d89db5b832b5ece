"""asv-gym: a Gymnasium benchmark for trajectory tracking of a kayak ASV under sea waves.

``import asv_gym`` registers ``ASVTracking-v1``, ``-v2`` and ``-v3`` (scalar and vector entry points;
v2: the BEM-consistent hull model, v3: v2 with the water velocity of its viscous and added-mass terms
averaged over the waterline and a rebuilt excitation, ``asv_gym/versions.py``); ``gym.make("asv_gym:ASVTracking-v1")``
works without the import.
"""

from gymnasium.envs.registration import register, registry

# first of the package: sets the thread defaults before numba starts its pool (asv_gym/threads.py)
from . import threads  # noqa: F401
from .envs import ASVTrackingEnv, ASVTrackingVectorEnv, RewardWeights
from .observation import OBS_NAMES, decode_observation
from .physics import SEA_STATE_NAMES, KayakParams, get_sea_state
from .trajectories import TRAJECTORY_NAMES

__version__ = "0.3.0"  # 0.2: ASVTracking-v1 physics; 0.3: reward, tasks, observation memory
ENV_ID = "ASVTracking-v1"

if ENV_ID not in registry:
    register(id=ENV_ID, entry_point="asv_gym.envs.tracking:ASVTrackingEnv",
             vector_entry_point="asv_gym.envs.vector:ASVTrackingVectorEnv",
             # the env truncates itself after episode_s / control_dt steps; a TimeLimit from the
             # spec would cut episode_s=240 or control_dt=0.05 at 1200 steps
             max_episode_steps=None)
ENV_ID_V2 = "ASVTracking-v2"  # the hull answers waves as its BEM database says (envs/tracking.py Version History)
if ENV_ID_V2 not in registry:
    register(id=ENV_ID_V2, entry_point="asv_gym.versions:make_env",
             vector_entry_point="asv_gym.versions:make_vector_env", kwargs={"version": 2}, max_episode_steps=None)
ENV_ID_V3 = "ASVTracking-v3"  # v2, the waterline-mean water velocity (envs/tracking.py Version History)
if ENV_ID_V3 not in registry:
    register(id=ENV_ID_V3, entry_point="asv_gym.versions:make_env",
             vector_entry_point="asv_gym.versions:make_vector_env", kwargs={"version": 3}, max_episode_steps=None)

from .tasks import register_task_envs  # noqa: E402  (after ENV_ID: the task ids build on it)

register_task_envs()  # asv_gym/Paper-v1 ... asv_gym/Hover-v1, and -v2, -v3

__all__ = ["ASVTrackingEnv", "ASVTrackingVectorEnv", "KayakParams", "RewardWeights", "decode_observation",
           "OBS_NAMES", "SEA_STATE_NAMES", "TRAJECTORY_NAMES", "get_sea_state", "ENV_ID",
           "ENV_ID_V2", "ENV_ID_V3"]
