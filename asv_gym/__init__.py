"""asv-gym: a Gymnasium benchmark for trajectory tracking of a kayak ASV under sea waves.

``import asv_gym`` registers ``ASVTracking-v1`` (scalar and vector entry points);
``gym.make("asv_gym:ASVTracking-v1")`` works without the import.
"""

from gymnasium.envs.registration import register, registry

from .envs import ASVTrackingEnv, ASVTrackingVectorEnv, RewardWeights
from .observation import OBS_NAMES, decode_observation
from .physics import SEA_STATE_NAMES, KayakParams, get_sea_state
from .trajectories import TRAJECTORY_NAMES

__version__ = "0.1.0"
ENV_ID = "ASVTracking-v1"
MAX_EPISODE_STEPS = 1200  # 120 s at the default control_dt = 0.1 s

if ENV_ID not in registry:
    register(id=ENV_ID, entry_point="asv_gym.envs.tracking:ASVTrackingEnv",
             vector_entry_point="asv_gym.envs.vector:ASVTrackingVectorEnv",
             max_episode_steps=MAX_EPISODE_STEPS)

__all__ = ["ASVTrackingEnv", "ASVTrackingVectorEnv", "KayakParams", "RewardWeights", "decode_observation",
           "OBS_NAMES", "SEA_STATE_NAMES", "TRAJECTORY_NAMES", "get_sea_state", "ENV_ID"]
