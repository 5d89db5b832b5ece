# rl-baselines3-zoo hyperparameters for asv-gym (rl_zoo3 2.9 format):
#   python -m rl_zoo3.train --algo sac --env ASVTracking-v1 --gym-packages asv_gym -conf hyperparams/sac.yml
# The settings of train/configs/sac.yaml with the env kwargs of the v1 agents (train/pretrained/README.md).
ASVTracking-v1: &asv
  n_envs: 8
  n_timesteps: !!float 4e5
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': False, 'clip_obs': 10.0}"
  learning_rate: lin_7.3e-4
  buffer_size: 300000
  learning_starts: 10000
  batch_size: 256
  tau: 0.01
  gamma: 0.99
  train_freq: 1
  gradient_steps: 2
  ent_coef: 'auto'
  policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.ReLU)"
  env_kwargs:
    sea_state: [2, 3, 4, 5, paper, paper_consistent]
    trajectory: [line, circle, figure8, random]
    observation_memory: integral
    current_m_s: [0.0, 0.3]
    wind_m_s: sea
    actuator_faults: {steering_offset_rad: [-0.05, 0.05]}
# a benchmark task by its env id (asv_gym.tasks): the task fixes sea states, trajectories and conditions;
# only the agent's interface is set here. The same env as python -m train --task realistic:
#   python -m rl_zoo3.train --algo sac --env asv_gym/Realistic-v1 --gym-packages asv_gym -conf hyperparams/sac.yml
asv_gym/Realistic-v1:
  <<: *asv
  env_kwargs:
    observation_memory: integral
