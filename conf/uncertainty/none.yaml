level: 0.0   # p: controller's masses and inertias scaled by U[1-p, 1+p]; 0 = exact model
seed: 0
