#!/usr/bin/env python3
"""Snakemake --cluster-status for Slurm without accounting: prints running, success or failed.

squeue knows pending and running jobs; scontrol show job knows finished ones for MinJobAge
(300 s by default) after they end. sacct is not used (it needs slurmdbd).
"""
import subprocess
import sys

RUNNING = {"PENDING", "RUNNING", "CONFIGURING", "COMPLETING", "REQUEUED", "RESIZING", "SUSPENDED", "STAGE_OUT",
           "SIGNALING", "REQUEUE_HOLD", "REQUEUE_FED", "RESV_DEL_HOLD"}
SUCCESS = {"COMPLETED"}


def state_from_squeue(job):
    r = subprocess.run(["squeue", "-h", "-j", job, "-o", "%T"], capture_output=True, text=True)
    return r.stdout.strip().split("\n")[0].strip() if r.returncode == 0 else ""


def state_from_scontrol(job):
    r = subprocess.run(["scontrol", "show", "job", "-o", job], capture_output=True, text=True)
    if r.returncode != 0:
        return ""
    for field in r.stdout.split():
        if field.startswith("JobState="):
            return field.split("=", 1)[1]
    return ""


def main():
    job = sys.argv[1].split(";")[0].strip()  # --parsable prints "id" or "id;cluster"
    state = state_from_squeue(job) or state_from_scontrol(job)
    if not state:
        # Neither knows the job any more (purged after MinJobAge): Snakemake checks the outputs itself.
        print("failed")
    elif state in RUNNING:
        print("running")
    elif state in SUCCESS:
        print("success")
    else:
        print("failed")


if __name__ == "__main__":
    main()
