algo: ppo_lstm
n_timesteps: 500000
n_envs: 16
policy: MlpLstmPolicy
policy_kwargs:
  lstm_hidden_size: 32
  n_lstm_layers: 1
  shared_lstm: false
  enable_critic_lstm: true
  net_arch:
    pi:
    - 64
    vf:
    - 64
  activation_fn: tanh
  log_std_init: -1.624825577474615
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
  observation_memory: null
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
learning_rate: 0.00020554062603827
n_steps: 256
batch_size: 1024
n_epochs: 4
gamma: 0.9795354054275105
gae_lambda: 0.9035278047694104
clip_range: 0.18473095986778093
ent_coef: 7.505241622349543e-05
vf_coef: 0.5
max_grad_norm: 0.5
