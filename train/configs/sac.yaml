# SAC on ASVTracking-v1 (rl-zoo style keys). Any key can be overridden: python -m train --algo sac -p key=value
n_timesteps: 500000
n_envs: 8                  # 8 env steps per gradient round: cheap data, costly updates
policy: MlpPolicy
policy_kwargs:
  net_arch: [64, 64]       # small nets: SAC is update-bound on 2 CPU cores
  activation_fn: relu
learning_rate: 7.3e-4
buffer_size: 300000
learning_starts: 10000
batch_size: 256
tau: 0.01
gamma: 0.99
train_freq: 1              # one vector step (= n_envs transitions) per rollout ...
gradient_steps: 2          # ... then 2 updates: 0.25 updates per transition
ent_coef: auto
normalize: {norm_obs: true, norm_reward: false, clip_obs: 10.0}  # obs only: SAC's Q targets use raw rewards
env_kwargs:
  sea_state: [0, 1, 2, 3, 4]
  trajectory: [line, circle, random]
  action_mode: rudder
eval_freq: 40000
eval_episodes: 10
eval_envs: 5
save_freq: 100000
save_replay_buffer: false  # true: resume with the buffer (~60 MB at 300k transitions)
seed: 0
env_version: 1             # hull model of ASVTracking-v1; 2: the BEM-consistent v2 (asv_gym/versions.py)
