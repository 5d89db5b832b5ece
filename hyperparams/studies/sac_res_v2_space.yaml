learning_rate: {type: float, low: 1.0e-4, high: 2.0e-3, log: true}
batch_size: {type: categorical, choices: [128, 256]}
tau: {type: float, low: 0.002, high: 0.05, log: true}
gamma: {type: float, low: 0.95, high: 0.995}
gradient_steps: {type: int, low: 1, high: 2}
policy_kwargs.net_arch: {type: categorical, choices: [[32, 32], [64, 64]]}
caps.temporal: {type: float, low: 0.1, high: 10.0, log: true}
caps.spatial: {type: float, low: 0.01, high: 1.0, log: true}
residual.scale: {type: categorical, choices: [0.1, 0.25, 0.5]}
