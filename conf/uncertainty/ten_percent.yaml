level: 0.1   # P&M §IV.2: "perturbed ... by up to 10%"
seed: 0
