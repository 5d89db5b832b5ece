"""Gymnasium envs around the physics in ``asv_gym.physics``."""

from .core import ACTION_MODES, RewardWeights, TrackingConfig
from .tracking import ASVTrackingEnv
from .vector import ASVTrackingVectorEnv

__all__ = ["ASVTrackingEnv", "ASVTrackingVectorEnv", "RewardWeights", "TrackingConfig", "ACTION_MODES"]
