learning_rate: {type: float, low: 3.0e-5, high: 1.0e-3, log: true}
n_epochs: {type: int, low: 3, high: 10}
gamma: {type: float, low: 0.95, high: 0.999}
gae_lambda: {type: float, low: 0.8, high: 0.99}
clip_range: {type: float, low: 0.1, high: 0.3}
ent_coef: {type: float, low: 1.0e-8, high: 1.0e-2, log: true}
policy_kwargs.log_std_init: {type: float, low: -2.5, high: -0.5}
residual.scale: {type: categorical, choices: [0.1, 0.25, 0.5]}
policy_kwargs.net_arch: {type: categorical, choices: [{pi: [64, 64], vf: [64, 64]}, {pi: [64, 64], vf: [256, 256]}]}
