# freeflyer fmu robot=<name> fmu.version=<2|3> fmu.out=PATH.fmu
# Builds the plant as a co-simulation FMU from the generated model C (fmu/README.md).
defaults:
  - fmu_schema   # structured schema (pipelines/app_schemas.py): typos, + keys and wrong types are refused
  - robot: pm_planar_3arm   # conf/robot/<name>.yaml, as in the run pipeline
  - _self_
  - override hydra/job_logging: stdout   # no fmu.log in the current folder
fmu:
  version: 2            # FMI 2 (2.0, most importers) or 3 (3.0)
  out: null             # the .fmu to write; null = ./freeflyer_<robot>_fmi<version>.fmu (current folder)
  rtol: 1.0e-10         # start values of the FMU's integrator tolerances (tunable parameters rtol, atol):
  atol: 1.0e-12         #   the Python plant's defaults (Robot.integrate)
  cc: null              # C compiler command; null = $CC, else cc, gcc or clang
hydra:
  run:
    dir: .            # the current folder: outputs are where the command says (no Hydra run folder)
  output_subdir: null  # no .hydra/ copy of the config written beside them
  job:
    chdir: false
