# SLURM clusters through submitit: freeflyer run -m hydra/launcher=slurm hydra.launcher.partition=<p> ...
# Runs are packed into array elements (runs_per_job) so start-up (~3 s) does not dominate ~0.5 s runs;
# complete runs are filtered out before submission. README "SLURM" says what the cluster needs.
defaults:
  - freeflyer_slurm      # hydra_plugins/freeflyer_sweeper/launcher.py: submitit_slurm with packing
runs_per_job: 20         # runs one after the other in one array element (~10 s of pm_capture)
timeout_min: 20          # per element: 20 runs take ~15 s; the limit leaves room for a slow node
max_num_timeout: 2       # requeues of an element that hits the limit (it resumes: recorded runs skip)
signal_delay_s: null     # s before the limit Submitit signals (USR2); null: 10 % of timeout_min, 2-120 s
name: run                # "run": the job is named freeflyer-<results folder name>
account: null            # sbatch --account
qos: null                # sbatch --qos
additional_parameters: {}  # any other sbatch option: 'hydra.launcher.additional_parameters={mail_type: FAIL, exclusive: true}'
setup: null              # shell lines run before each element, e.g. ["module load python/3.11", "source venv/bin/activate"]
cpus_per_task: 1         # runs are single-threaded
mem_gb: 2
tasks_per_node: 1
nodes: 1
array_parallelism: 64    # elements of the array running at once (keep total elements <= MaxArraySize)
partition: null          # set hydra.launcher.partition for your cluster
progress_interval: 10.0  # s between progress lines in the submitting terminal
