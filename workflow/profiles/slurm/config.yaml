# Snakemake profile for `flocsim sweep run SWEEP -o DIR --slurm`: each run is one Slurm job
# (generic cluster mode: sbatch, no Slurm accounting needed), the analyses run locally.
# Partition, time limit or account: add them to the sbatch line (e.g. --partition=long), or
# copy this folder and pass it with --profile.
cluster: "sbatch --parsable --job-name=flocsim-{wildcards.run} --cpus-per-task={threads} --ntasks=1 --output=runs/{wildcards.run}/slurm-%j.out"
cluster-cancel: "scancel"
jobs: 64
latency-wait: 30
max-jobs-per-second: 10
