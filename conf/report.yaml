# freeflyer report results=DIR out=OUTDIR
# DIR: a results directory (a sweep's Hive-style run tree, with table1.json, jstar_convergence.json,
# selfcheck.json beside the runs when the main job made them); OUTDIR: where index.html, report.md,
# claims.json and figures/ go.
defaults:
  - report_schema   # structured schema (pipelines/app_schemas.py): typos, + keys and wrong types are refused
  - _self_
  - override hydra/job_logging: stdout   # no log file in the Hydra run directory
results: ???
out: ???
gif_frames: 48        # frames of the animated P&M Fig. 4(b)
on_error: raise       # raise: a damaged run (corrupt record, interrupted run, samples not matching) is an error,
                      # one line each, nothing written; skip: warn and report the rest
hydra:
  run:
    dir: .            # the current folder: outputs are where the command says (no Hydra run folder)
  output_subdir: null  # no .hydra/ copy of the config written beside them
  job:
    chdir: false
