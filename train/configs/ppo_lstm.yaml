# RecurrentPPO (sb3-contrib) with an LSTM actor and critic: memory learned instead of the hand-made
# cross-track integral (no observation_memory). PPO's own settings otherwise (train/configs/ppo.yaml).
# Measured here: ~1.1 k env-steps/s with 16 envs, LSTM 32, n_steps 256, 4 epochs (docs/results.md).
n_timesteps: 1000000
n_envs: 16                 # vehicles in the native vector env (one process)
policy: MlpLstmPolicy
policy_kwargs:
  lstm_hidden_size: 32     # small: the sequence update, not the env, bounds the speed on 2 cores
  n_lstm_layers: 1
  shared_lstm: false
  enable_critic_lstm: true
  net_arch: {pi: [64], vf: [64]}
  activation_fn: tanh
  log_std_init: -0.5
  ortho_init: true
learning_rate: lin_3e-4
n_steps: 256               # per env: 16 x 256 = 4096 steps per update, sequences of 256 steps
batch_size: 1024
n_epochs: 4
gamma: 0.99
gae_lambda: 0.95
clip_range: 0.2
ent_coef: 0.0
vf_coef: 0.5
max_grad_norm: 0.5
normalize: {norm_obs: true, norm_reward: true, clip_obs: 10.0}
env_kwargs:
  sea_state: [0, 1, 2, 3, 4]
  trajectory: [line, circle, random]
  action_mode: rudder
eval_freq: 200000
eval_episodes: 10
eval_envs: 5
save_freq: 500000
seed: 0
env_version: 1             # hull model of ASVTracking-v1; 2: the BEM-consistent v2 (asv_gym/versions.py)
