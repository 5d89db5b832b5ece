# PPO on ASVTracking-v1 (rl-zoo style keys). Any key can be overridden: python -m train --algo ppo -p key=value
n_timesteps: 3000000
n_envs: 16                 # vehicles in the native vector env (one process)
policy: MlpPolicy
policy_kwargs:
  net_arch: {pi: [64, 64], vf: [64, 64]}
  activation_fn: tanh
  log_std_init: -0.5
  ortho_init: true
learning_rate: lin_3e-4    # linear decay to 0 over training
n_steps: 512               # per env: 16 x 512 = 8192 steps per update
batch_size: 1024
n_epochs: 10
gamma: 0.99
gae_lambda: 0.95
clip_range: 0.2
ent_coef: 0.0
vf_coef: 0.5
max_grad_norm: 0.5
normalize: {norm_obs: true, norm_reward: true, clip_obs: 10.0}   # VecNormalize; eval env uses synced obs stats
env_kwargs:
  sea_state: [0, 1, 2, 3, 4]            # drawn per episode (domain randomisation)
  trajectory: [line, circle, random]
  action_mode: rudder
eval_freq: 200000          # timesteps between validation evaluations
eval_episodes: 10
eval_envs: 5
save_freq: 500000          # timesteps between atomic checkpoints
seed: 0
env_version: 1             # hull model of ASVTracking-v1; 2: the BEM-consistent v2 (asv_gym/versions.py)
