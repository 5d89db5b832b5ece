# rl-baselines3-zoo hyperparameters for asv-gym (rl_zoo3 2.9 format). Reproduce a reasonable agent:
#   pip install rl_zoo3 -e .        # in the asv-gym checkout
#   python -m rl_zoo3.train --algo ppo --env ASVTracking-v1 --gym-packages asv_gym -conf hyperparams/ppo.yml
# The same settings as train/configs/ppo.yaml with the env kwargs of the shipped v1 PPO
# (train/pretrained/README.md); the zoo steps 16 single envs (DummyVecEnv), slower than
# `python -m train`, which uses the native vector env.
ASVTracking-v1: &asv
  n_envs: 16
  n_timesteps: !!float 5e6
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': True, 'clip_obs': 10.0}"
  n_steps: 512
  batch_size: 1024
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  learning_rate: lin_3e-4
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), activation_fn=nn.Tanh, log_std_init=-0.5, ortho_init=True)"
  env_kwargs:
    sea_state: [2, 3, 4, 5, paper, paper_consistent]
    trajectory: [line, circle, figure8, random]
    observation_memory: integral
    current_m_s: [0.0, 0.3]
    wind_m_s: sea
    actuator_faults: {steering_offset_rad: [-0.05, 0.05]}
# a benchmark task by its env id (asv_gym.tasks): the task fixes sea states, trajectories and conditions;
# only the agent's interface is set here. The same env as python -m train --task realistic:
#   python -m rl_zoo3.train --algo ppo --env asv_gym/Realistic-v1 --gym-packages asv_gym -conf hyperparams/ppo.yml
asv_gym/Realistic-v1:
  <<: *asv
  env_kwargs:
    observation_memory: integral
