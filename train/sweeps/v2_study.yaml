# The ASVTracking-v2 study of the README ("Seeds, the bound and the normalised score"): the tuned
# residual PPO and CAPS-SAC and the added RecurrentPPO and TQC, five seeds each (20 trials), on the
# rudder agents' training mix as their configs hold it (the task below adds nothing to it).
#   python -m train.sweep train/sweeps/v2_study.yaml --out sweeps/v2_study            # Ray, this machine
#   python -m train.sweep train/sweeps/v2_study.yaml --out sweeps/v2_study --resume   # next session
# Then evaluate the trials' run folders on the benchmark tasks and aggregate (docs/results.md):
#   python -m eval --tasks paper line curves realistic paper_platform --env-version 2 --episodes 5 \
#       --policies lyapunov los_pid mpc sweeps/v2_study/trials/* --out reports/v2_study
#   python -m train.study reports/v2_study --bound ... --algo 'ppo_tuned=*ppo_tuned*' ... --out reports/study
# The sweep's own held-out evaluation scores each trial on the training mix (eval.episodes per
# (sea state, trajectory)); the benchmark's numbers are eval's, on the tasks.
name: v2_study
algos:
  ppo_tuned: {algo: ppo, config: ../configs/ppo_residual_v2.yaml}
  sac_tuned: {algo: sac, config: ../configs/sac_residual_v2.yaml}
  ppo_lstm: {algo: ppo_lstm, config: ../configs/ppo_lstm_residual_v2.yaml}
  tqc: {algo: tqc, config: ../configs/tqc_residual_v2.yaml}
seeds: [1, 2, 3, 4, 5]
tasks:
  - {name: mix}
cpus_per_trial: 1
eval: {episodes: 2}
