level: 0.0   # p: controller's masses and inertias scaled by U[1-p, 1+p]; 0 = exact model
seed: 0
bodies: all  # which bodies are perturbed: all (default; P&M §IV.2 does not say) | spacecraft | links
