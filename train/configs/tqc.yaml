# TQC (sb3-contrib; Kuznetsov et al. 2020): SAC with quantile critics whose top quantiles are dropped
# (controls the critics' over-estimation). SAC's settings otherwise (train/configs/sac.yaml).
n_timesteps: 500000
n_envs: 8
policy: MlpPolicy
policy_kwargs:
  net_arch: [64, 64]       # small nets: update-bound on 2 CPU cores
  activation_fn: relu
  n_critics: 2
  n_quantiles: 25
learning_rate: 7.3e-4
buffer_size: 300000
learning_starts: 10000
batch_size: 256
tau: 0.01
gamma: 0.99
train_freq: 1
gradient_steps: 2
ent_coef: auto
top_quantiles_to_drop_per_net: 2
normalize: {norm_obs: true, norm_reward: false, clip_obs: 10.0}
env_kwargs:
  sea_state: [0, 1, 2, 3, 4]
  trajectory: [line, circle, random]
  action_mode: rudder
eval_freq: 40000
eval_episodes: 10
eval_envs: 5
save_freq: 100000
save_replay_buffer: false
seed: 0
env_version: 1             # hull model of ASVTracking-v1; 2: the BEM-consistent v2 (asv_gym/versions.py)
