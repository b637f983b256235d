level: 0.1   # P&M §IV.2: "perturbed ... by up to 10%"
seed: 0
bodies: all  # which bodies are perturbed: all (default; P&M §IV.2 does not say) | spacecraft | links
