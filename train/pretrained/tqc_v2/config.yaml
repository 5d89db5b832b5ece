algo: tqc
n_timesteps: 40000
n_envs: 8
policy: MlpPolicy
policy_kwargs:
  net_arch:
  - 32
  - 32
  activation_fn: relu
  n_critics: 2
  n_quantiles: 25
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
  reward:
    rate: 0.5
    effort: 0.05
eval_freq: 10000
eval_episodes: 10
eval_envs: 5
save_freq: 100000
save_interval_s: 600.0
seed: 2
save_replay_buffer: false
keep_checkpoints: 0
device: cpu
verbose: 0
progress_interval_s: 60.0
residual:
  base: los_pid
  scale: 0.25
env_version: 2
caps: null
learning_rate: 0.001915931999848566
buffer_size: 300000
learning_starts: 5000
batch_size: 256
tau: 0.04185531425256879
gamma: 0.9572145086496072
train_freq: 1
gradient_steps: 1
ent_coef: auto
top_quantiles_to_drop_per_net: 2
