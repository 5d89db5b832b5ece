algo: ppo
n_timesteps: 500000
n_envs: 16
policy: MlpPolicy
policy_kwargs:
  net_arch:
    pi:
    - 64
    - 64
    vf:
    - 64
    - 64
  activation_fn: tanh
  log_std_init: -1.2
  ortho_init: true
normalize:
  norm_obs: true
  norm_reward: true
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
eval_freq: 100000
eval_episodes: 10
eval_envs: 5
save_freq: 500000
save_interval_s: 600.0
seed: 4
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
learning_rate: lin_3e-4
n_steps: 512
batch_size: 1024
n_epochs: 10
gamma: 0.99
gae_lambda: 0.95
clip_range: 0.2
ent_coef: 0.0
vf_coef: 0.5
max_grad_norm: 0.5
