algo: sac
n_timesteps: 700000
n_envs: 8
policy: MlpPolicy
policy_kwargs:
  net_arch:
  - 64
  - 64
  activation_fn: relu
normalize:
  norm_obs: true
  norm_reward: false
  clip_obs: 10.0
env_kwargs:
  sea_state:
  - 0
  - 1
  - 2
  - 3
  - 4
  - 5
  trajectory:
  - line
  - circle
  - random
  action_mode: rudder
  reward:
    scale_m: 1.0
eval_freq: 40000
eval_episodes: 10
eval_envs: 5
save_freq: 100000
seed: 1
save_replay_buffer: false
keep_checkpoints: 0
device: cpu
verbose: 0
learning_rate: lin_7.3e-4
buffer_size: 300000
learning_starts: 10000
batch_size: 256
tau: 0.01
gamma: 0.99
train_freq: 1
gradient_steps: 2
ent_coef: auto
