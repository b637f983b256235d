# The cluster path on one machine (submitit's local executor): what CI uses to test the SLURM setup.
defaults:
  - freeflyer_submitit_local
runs_per_job: 2
timeout_min: 10
cpus_per_task: 1
mem_gb: 2
tasks_per_node: 1
nodes: 1
progress_interval: 1.0
