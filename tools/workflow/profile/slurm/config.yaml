# Snakemake 7 profile for Slurm without accounting (no slurmdbd): jobs go through sbatch, their state
# comes from squeue/scontrol (status.py) instead of sacct. Use: snakemake --profile tools/workflow/profile/slurm
# Paths here are relative to this folder when the file exists there (Snakemake's profile rule).
# Job logs: .snakemake/slurm-JOBID.out in the working directory (sbatch needs an existing folder).
cluster: "sbatch --parsable --job-name=js-{rule}-{wildcards} --cpus-per-task={threads} --output=.snakemake/slurm-%j.out"
cluster-status: "status.py"
cluster-cancel: "scancel"
jobs: 16
latency-wait: 30
max-status-checks-per-second: 2
printshellcmds: true
keep-going: false
