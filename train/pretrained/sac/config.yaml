algo: sac
n_timesteps: 400000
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
  - 2
  - 3
  - 4
  - 5
  - paper
  - paper_consistent
  trajectory:
  - line
  - circle
  - figure8
  - random
  action_mode: rudder
  observation_memory: integral
  current_m_s:
  - 0.0
  - 0.3
  wind_m_s: sea
  actuator_faults:
    steering_offset_rad:
    - -0.05
    - 0.05
eval_freq: 40000
eval_episodes: 10
eval_envs: 5
save_freq: 100000
save_interval_s: 600.0
seed: 1
save_replay_buffer: false
keep_checkpoints: 0
device: cpu
verbose: 0
progress_interval_s: 60.0
learning_rate: lin_7.3e-4
buffer_size: 300000
learning_starts: 10000
batch_size: 256
tau: 0.01
gamma: 0.99
train_freq: 1
gradient_steps: 2
ent_coef: auto
