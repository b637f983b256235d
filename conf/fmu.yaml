# python -m pipelines.fmu robot=<name> fmu.version=<2|3> fmu.out=PATH.fmu
# Builds the plant as a co-simulation FMU from the generated model C (fmu/README.md).
defaults:
  - robot: pm_planar_3arm   # conf/robot/<name>.yaml, as in the run pipeline
  - _self_
fmu:
  version: 2            # FMI 2 (2.0, most importers) or 3 (3.0)
  out: null             # the .fmu to write; null = <run dir>/freeflyer_<robot>_fmi<version>.fmu
  rtol: 1.0e-10         # start values of the FMU's integrator tolerances (tunable parameters rtol, atol):
  atol: 1.0e-12         #   the Python plant's defaults (Robot.integrate)
  cc: null              # C compiler command; null = $CC, else cc, gcc or clang
hydra:
  run:
    dir: outputs/fmu/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
