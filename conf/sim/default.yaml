t_final: null        # s; null = the scenario's duration
control_rate: 100.0  # Hz, zero-order hold (not given in the paper)
output_rate: 20.0    # Hz, rows in results.parquet
rtol: 1.0e-10        # Dormand-Prince 5(4) between control updates (atol 1e-12)
plant: native        # native | fmu (FMU plant: later issue)
