t_final: null        # s; null = the scenario's duration
control_rate: 100.0  # Hz, zero-order hold (not given in the paper)
output_rate: 20.0    # Hz, rows of the samples file
rtol: 1.0e-10        # Dormand-Prince 5(4) between control updates (atol 1e-11)
plant: native        # native (Robot.integrate) | fmu (the plant FMU through FMPy, same integrator)
fmu: null            # plant=fmu: a .fmu file; null = build the robot's FMU once (code cache)
