# PPO vs SAC on three tracking tasks, 5 seeds each (30 trials): python -m train.sweep train/sweeps/ppo_vs_sac.yaml
# Budgets are those of train/configs/{ppo,sac}.yaml; on 2 cores this is a cluster job (--address).
name: ppo_vs_sac
algos: [ppo, sac]
seeds: 5
tasks:
  - {name: line_sea3, env_kwargs: {sea_state: 3, trajectory: line}}
  - {name: circle_sea3, env_kwargs: {sea_state: 3, trajectory: circle}}
  - {name: random_sea4, env_kwargs: {sea_state: 4, trajectory: random}}
cpus_per_trial: 1
eval: {episodes: 20}
