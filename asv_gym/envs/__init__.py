"""Gymnasium envs around the physics in ``asv_gym.physics``."""

from .config import ACTION_MODES, TrackingConfig
from .reward import RewardWeights
from .tracking import ASVTrackingEnv
from .vector import ASVTrackingVectorEnv

__all__ = ["ASVTrackingEnv", "ASVTrackingVectorEnv", "RewardWeights", "TrackingConfig", "ACTION_MODES"]
