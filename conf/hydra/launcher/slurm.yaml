# SLURM clusters through submitit: python -m pipelines.run -m hydra/launcher=slurm hydra.launcher.partition=<p> ...
# One pm_capture run takes ~0.5 s and < 0.5 GB; a job array element per run is the simple, robust choice.
defaults:
  - submitit_slurm
timeout_min: 20          # a single run takes seconds; 20 min leaves room for a slow node
cpus_per_task: 1         # runs are single-threaded
mem_gb: 2
tasks_per_node: 1
nodes: 1
array_parallelism: 64    # jobs of the array running at once
partition: null          # set hydra.launcher.partition for your cluster
