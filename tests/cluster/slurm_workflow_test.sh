#!/usr/bin/env bash
# The cohort workflow (tools/workflow) on a real single-node Slurm, ctest `cluster`.
#
# Starts munged (a unix socket), slurmctld and slurmd on this machine, listening on 127.0.0.1 only
# (CommunicationParameters=NoCtldInAddrAny,NoInAddrAny; controller and node at 127.0.0.1), with a
# munge key and a minimal slurm.conf in a temporary folder, runs the workflow through sbatch on a two-subject manifest of screw phantoms,
# checks that every job ran under slurmd (each job's record holds a SLURM_JOB_ID that Slurm knows),
# runs the same manifest locally with --cores 2, and compares the results apart from timings. Every
# daemon it started is stopped by its PID on exit.
#
# Usage: slurm_workflow_test.sh JOINTSYNTH_BINARY SOURCE_DIR
# Exit codes: 0 pass, 1 fail, 77 skipped (Slurm, munge or Snakemake missing or not startable)
# outside CI; under CI=true a Slurm that cannot be started is a failure.
set -uo pipefail

BIN=$(readlink -f "$1")
SRC=$(readlink -f "$2")
WF="$SRC/tools/workflow"
SKIP=77

skip_or_fail() {
  if [ "${CI:-}" = "true" ]; then
    echo "FAIL (CI): $*"
    exit 1
  fi
  echo "SKIP: $*"
  exit $SKIP
}
fail() {
  echo "FAIL: $*"
  exit 1
}

for tool in munged mungekey slurmctld slurmd sbatch squeue scontrol snakemake python3; do
  command -v "$tool" >/dev/null 2>&1 || PATH="$PATH:/usr/sbin:/sbin"
  command -v "$tool" >/dev/null 2>&1 || skip_or_fail "$tool not found (tools/install_deps.sh installs slurm-wlm, munge, snakemake)"
done

T=$(mktemp -d /tmp/jointsynth_cluster.XXXXXX)
chmod 0700 "$T"
PIDS=()
cleanup() {
  local rc=$?
  # Jobs first (while slurmctld is up), then the daemons, each by the PID this script started.
  if [ -n "${SLURM_CONF:-}" ] && [ ${#PIDS[@]} -gt 0 ]; then
    scancel --quiet --user="$(id -un)" >/dev/null 2>&1 || true
  fi
  for ((k = ${#PIDS[@]} - 1; k >= 0; k--)); do
    kill "${PIDS[$k]}" 2>/dev/null || true
  done
  for pid in "${PIDS[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
    wait "$pid" 2>/dev/null || true
  done
  if [ $rc -ne 0 ] && [ $rc -ne $SKIP ]; then
    for log in "$T"/*.log "$T"/slurm/.snakemake/slurm-*.out; do
      [ -f "$log" ] && { echo "--- $log"; grep -v pmix "$log" | tail -20; }
    done
  fi
  rm -rf "$T"
  exit $rc
}
trap cleanup EXIT
trap 'exit 1' INT TERM

free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1]); s.close()'; }

# --- munge: a key, a socket in $T --------------------------------------------------------------
mkdir -p "$T/munge"
chmod 0700 "$T/munge"
mungekey --create --keyfile="$T/munge/munge.key" --bits=1024 >/dev/null 2>&1 ||
  dd if=/dev/urandom of="$T/munge/munge.key" bs=1 count=1024 status=none
chmod 0400 "$T/munge/munge.key"
MUNGE_SOCKET="$T/munge/munge.socket"
munged --foreground --force --key-file="$T/munge/munge.key" --socket="$MUNGE_SOCKET" \
  --pid-file="$T/munge/munged.pid" --log-file="$T/munged.log" --seed-file="$T/munge/munge.seed" \
  >"$T/munged.out.log" 2>&1 &
PIDS+=($!)
for _ in $(seq 50); do [ -S "$MUNGE_SOCKET" ] && break; sleep 0.1; done
[ -S "$MUNGE_SOCKET" ] || skip_or_fail "munged did not start (see $T/munged.log)"

# --- slurm.conf: one node, localhost only ------------------------------------------------------
CTLD_PORT=$(free_port)
SLURMD_PORT=$(free_port)
CPUS=$(nproc)
mkdir -p "$T/state" "$T/spool"
cat >"$T/slurm.conf" <<CONF
ClusterName=jointsynth-test
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
CommunicationParameters=NoInAddrAny,NoCtldInAddrAny
SlurmUser=$(id -un)
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$MUNGE_SOCKET
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/slurmctld.log
SlurmdLogFile=$T/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
MinJobAge=600
SlurmdTimeout=60
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$CPUS State=UNKNOWN
PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$T/slurm.conf"

slurmctld -D -i -f "$SLURM_CONF" >"$T/slurmctld.out.log" 2>&1 &
PIDS+=($!)
slurmd -D -N localhost -f "$SLURM_CONF" >"$T/slurmd.out.log" 2>&1 &
PIDS+=($!)
up=0
for _ in $(seq 150); do
  if sinfo -h -N -o "%T" 2>/dev/null | grep -qE "^(idle|mixed|allocated)"; then up=1; break; fi
  sleep 0.2
done
[ $up -eq 1 ] || skip_or_fail "Slurm did not come up (node state: $(sinfo -h -N -o %T 2>&1 | head -1))"
echo "Slurm up: slurmctld on 127.0.0.1:$CTLD_PORT, slurmd on 127.0.0.1:$SLURMD_PORT ($CPUS CPUs)"

# --- the cohort: two screw phantoms ------------------------------------------------------------
mkdir -p "$T/inputs"
"$BIN" phantom-joint --out "$T/inputs/barrel42" --voxel-mm 1.0 --inclination-deg 42 --deviation-deg 16 >/dev/null || fail "phantom-joint barrel"
"$BIN" phantom-joint --out "$T/inputs/barrel55" --voxel-mm 1.0 --inclination-deg 55 --deviation-deg -10 >/dev/null ||
  fail "phantom-joint barrel55"
cat >"$T/inputs/manifest.csv" <<CSV
subject,fixed,moving,side,fixed_kinematics,moving_kinematics,scene
barrel42,,,right,,,barrel42/scene.toml
barrel55,,,left,,,barrel55/scene.toml
CSV
cat >"$T/inputs/config.yaml" <<YAML
manifest: $T/inputs/manifest.csv
jointsynth: $BIN
threads: 1
rom_grid: ["yaw=-4:4:4", "roll=-4:4:4"]
YAML

run_workflow() {  # DIR ARGS...
  local dir=$1
  shift
  mkdir -p "$dir"
  (cd "$dir" && snakemake -s "$WF/Snakefile" --configfile "$T/inputs/config.yaml" "$@") >"$dir.log" 2>&1
}

echo "== workflow through sbatch"
run_workflow "$T/slurm" --profile "$WF/profile/slurm" --jobs 4 || { tail -40 "$T/slurm.log"; fail "the Slurm run failed"; }
echo "== workflow locally, --cores 2"
run_workflow "$T/local" --cores 2 || { tail -40 "$T/local.log"; fail "the local run failed"; }

# --- checks ------------------------------------------------------------------------------------
status=0
jobs=0
for rec in $(cd "$T/slurm" && find . -name '*.job.json' | sort); do
  id=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["slurm_job_id"])' "$T/slurm/$rec")
  if [ -z "$id" ]; then
    echo "FAIL: $rec: no SLURM_JOB_ID (did not run under slurmd)"
    status=1
  elif ! scontrol show job "$id" >/dev/null 2>&1; then
    echo "FAIL: $rec: Slurm does not know job $id"
    status=1
  else
    jobs=$((jobs + 1))
  fi
  lid=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["slurm_job_id"])' "$T/local/$rec" 2>/dev/null)
  [ -z "$lid" ] || { echo "FAIL: local $rec claims Slurm job $lid"; status=1; }
done
# 2 subjects × (scene, simulate, rom) + cohort; no invivo without kinematics.
[ $jobs -eq 7 ] || { echo "FAIL: expected 7 jobs that ran under Slurm, found $jobs"; status=1; }

# FILE: drop the columns named seconds (CSV) or the timing keys (JSON). Of a run.json's "files"
# hashes, the one of a file with a seconds column (path.csv) goes too: it covers those timings. The
# other hashes (scene.toml, transforms.csv) are compared; check_file_hashes checks every one against
# its file.
strip_timings() {
  python3 - "$1" <<'PY'
import csv, json, os, sys
p = sys.argv[1]
if p.endswith(".csv"):
    rows = list(csv.reader(open(p)))
    keep = [i for i, c in enumerate(rows[0]) if c != "seconds"]
    for r in rows:
        print(",".join(r[i] for i in keep))
else:
    j = json.load(open(p))
    def timed(name):  # a CSV beside run.json whose header names a seconds column
        path = os.path.join(os.path.dirname(p), name)
        if not name.endswith(".csv") or not os.path.isfile(path):
            return False
        with open(path, newline="") as f:
            return "seconds" in next(csv.reader(f), [])
    if isinstance(j.get("files"), dict):
        j["files"] = {k: v for k, v in j["files"].items() if not timed(k)}
    def clean(o):
        if isinstance(o, dict):
            return {k: clean(v) for k, v in o.items()
                    if k not in ("timings", "threads", "seconds_in_steps", "seconds_this_invocation", "seconds_per_step")}
        if isinstance(o, list):
            return [clean(v) for v in o]
        return o
    print(json.dumps(clean(j), indent=1, sort_keys=True))
PY
}
compared=0
for f in cohort/cohort.csv cohort/cohort.md \
  subjects/barrel42/simulate/path.csv subjects/barrel42/rom/rom.csv subjects/barrel42/rom/rom.json \
  subjects/barrel55/simulate/path.csv subjects/barrel55/rom/rom.csv subjects/barrel55/simulate/run.json; do
  if ! diff <(strip_timings "$T/slurm/$f") <(strip_timings "$T/local/$f") >"$T/diff.txt"; then
    echo "FAIL: $f differs between the Slurm and the local run:"
    head -20 "$T/diff.txt"
    status=1
  fi
  compared=$((compared + 1))
done
# Every run folder's run.json: scene.toml, path.csv and transforms.csv are recorded, and each file it
# records has the FNV-1a 64 hash it records (16 hex digits, computed here as sim/run/run_files.cc
# defines it), path.csv included.
check_file_hashes() {  # RUN_JSON: prints a FAIL line per problem, exits 1 on any
  python3 - "$1" <<'PY'
import json, os, sys
p = sys.argv[1]
def fnv1a64(data):
    h = 0xcbf29ce484222325
    for b in data:
        h = ((h ^ b) * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    return "%016x" % h
files = json.load(open(p)).get("files", {})
bad = ["FAIL: %s: no hash of %s" % (p, n) for n in ("scene.toml", "path.csv", "transforms.csv") if n not in files]
for name, entry in files.items():
    path = os.path.join(os.path.dirname(p), name)
    got = fnv1a64(open(path, "rb").read()) if os.path.isfile(path) else "no such file"
    if got != entry.get("fnv1a64"):
        bad.append("FAIL: %s: files.%s records %s, the file hashes to %s" % (p, name, entry.get("fnv1a64"), got))
for line in bad:
    print(line)
sys.exit(1 if bad else 0)
PY
}
hashed=0
for run in slurm local; do
  for rj in "$T/$run"/subjects/*/simulate/run.json; do
    [ -f "$rj" ] || continue
    check_file_hashes "$rj" || status=1
    hashed=$((hashed + 1))
  done
done
[ $hashed -eq 4 ] || { echo "FAIL: expected 4 simulate run.json files, found $hashed"; status=1; }
[ -s "$T/slurm/cohort/cohort.svg" ] || { echo "FAIL: no cohort.svg"; status=1; }
echo "cohort.csv (Slurm run):"
cat "$T/slurm/cohort/cohort.csv"
[ $status -eq 0 ] && echo "PASS: $jobs jobs ran under slurmd; $compared result files equal the local --cores 2 run apart from timings; $hashed run.json files' hashes match their files"
exit $status
