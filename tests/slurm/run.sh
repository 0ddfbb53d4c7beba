#!/usr/bin/env bash
# The README's Slurm job array on a real Slurm: a one-node cluster on localhost (Debian's
# slurm-wlm and munge, installed when missing, as root), the README's script submitted as it is
# written there, its shards merged as its last line says, and the merged sweep.csv and
# sweep-mean.csv checked equal to those of the same sweep run unsharded, the timing columns
# aside. The daemons are stopped at the end, however it ends. Usage: tests/slurm/run.sh [OUT],
# OUT defaulting to target/ci-slurm.
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$PWD
out=$(realpath -m "${1:-target/ci-slurm}")
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    apt-get update -q
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q slurm-wlm munge >/dev/null
fi
cargo build --release --quiet
export PATH="$root/target/release:$PATH"
rm -rf "$out"
mkdir -p "$out/etc" "$out/spool/ctld" "$out/spool/d" "$out/log" "$out/work"

# The cluster: this host as its only node, declared with 8 CPUs (a task of the README's array
# asks for 4) whatever it has; config_overrides keeps slurmd from correcting that.
node=$(hostname -s)
cat >"$out/etc/slurm.conf" <<CONF
ClusterName=dem2d-ci
SlurmctldHost=$node(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
StateSaveLocation=$out/spool/ctld
SlurmdSpoolDir=$out/spool/d
SlurmctldPidFile=$out/slurmctld.pid
SlurmdPidFile=$out/slurmd.pid
SlurmctldLogFile=$out/log/slurmctld.log
SlurmdLogFile=$out/log/slurmd.log
SlurmctldPort=6817
SlurmdPort=6818
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SlurmdParameters=config_overrides
ReturnToService=2
MpiDefault=none
NodeName=$node NodeAddr=127.0.0.1 CPUs=8 State=UNKNOWN
PartitionName=ci Nodes=$node Default=YES MaxTime=INFINITE State=UP
AuthInfo=socket=$out/munge.socket
CONF
cat >"$out/etc/cgroup.conf" <<CONF
CgroupPlugin=cgroup/v1
CgroupMountpoint=/sys/fs/cgroup
ConstrainCores=no
ConstrainRAMSpace=no
CONF
export SLURM_CONF="$out/etc/slurm.conf"

munge_socket="$out/munge.socket"
stop() {
    for pidfile in "$out/slurmd.pid" "$out/slurmctld.pid" "$out/munged.pid"; do
        [ -s "$pidfile" ] && kill "$(cat "$pidfile")" 2>/dev/null || true
    done
}
trap stop EXIT
# munged runs as root here, on a socket of its own; the key is the package's.
/usr/sbin/munged --force --socket="$munge_socket" --pid-file="$out/munged.pid" \
    --log-file="$out/log/munged.log" --seed-file="$out/munge.seed"
export MUNGE_SOCKET="$munge_socket"
/usr/sbin/slurmctld -c
/usr/sbin/slurmd
for _ in $(seq 60); do
    sinfo -h -o '%T' 2>/dev/null | grep -qx idle && break
    sleep 1
done
sinfo

# The README's script, as written there.
awk '/one shard per task of a Slurm job array/ {found=1} found && /^```sh$/ {inside=1; next}
     inside && /^```$/ {exit} inside {print}' README.md >"$out/work/array.sh"
grep -q '^#SBATCH --array' "$out/work/array.sh"
cd "$out/work"
started=$(date +%s)
sbatch --wait --output="$out/log/array-%a.out" array.sh
echo "the array ran in $(($(date +%s) - started)) s"
merge=$(sed -n 's/^# afterwards, once: //p' array.sh)
eval "$merge"

# The same sweep unsharded.
dem2d sweep paper-fig1 --seeds 8 --jobs 2 --quiet --out runs/unsharded
python3 - runs/paper-fig1-sweep runs/unsharded <<'PY'
import csv, sys
timing = {"wall_seconds", "particle_steps_per_second"}
for table in ["sweep.csv", "sweep-mean.csv"]:
    merged, whole = ([row for row in csv.DictReader(open(f"{d}/{table}"))] for d in sys.argv[1:])
    assert len(merged) == len(whole) > 0, (table, len(merged), len(whole))
    for a, b in zip(merged, whole):
        for key in a:
            if not any(t in key for t in timing):
                assert a[key] == b[key], (table, key, a[key], b[key])
    print(f"{table}: {len(merged)} rows, equal to the unsharded sweep's but for the timing columns")
PY
