# A throw-away single-node Slurm cluster on localhost, for tests (sourced, not run):
#
#   source scripts/slurm_local.sh
#   slurm_local_start DIR     # munged, slurmctld, slurmd with their state under DIR
#   sbatch ...                # SLURM_CONF points at DIR/slurm.conf
#   slurm_local_stop          # stops the three daemons (by their pid files); idempotent
#
# Nothing outside DIR is touched: own munge key and socket, own slurm.conf, state and spool
# folders, free TCP ports chosen at start, and plugins that need no cgroups or accounting
# (proctrack/linuxproc, task/none, jobacct_gather/none, accounting_storage/none), so it runs in
# a container. Needs Debian's slurm-wlm and munge (slurm_local_install installs them).

slurm_local_install() {
  local missing=()
  for pkg in slurm-wlm munge; do
    [[ "$(dpkg-query -W -f='${db:Status-Status}' "$pkg" 2>/dev/null)" == installed ]] ||
      missing+=("$pkg")
  done
  ((${#missing[@]} == 0)) && return 0
  local sudo=()
  ((EUID == 0)) || sudo=(sudo)
  echo "slurm_local: installing ${missing[*]}"
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >/dev/null
}

# Free TCP ports on 127.0.0.1 (bound, then released: a race is possible but unlikely).
_slurm_local_ports() {
  python3 -c '
import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*[x.getsockname()[1] for x in s])'
}

_slurm_local_wait() {  # _slurm_local_wait SECONDS WHAT COMMAND...
  local seconds=$1 what=$2
  shift 2
  for ((i = 0; i < seconds * 5; ++i)); do
    "$@" >/dev/null 2>&1 && return 0
    sleep 0.2
  done
  echo "slurm_local: $what did not come up in $seconds s; logs in $SLURM_LOCAL_DIR" >&2
  tail -n 20 "$SLURM_LOCAL_DIR"/*.log >&2 || true
  return 1
}

slurm_local_start() {
  local dir=$1
  SLURM_LOCAL_DIR=$dir
  mkdir -p "$dir"/{munge,state,spool}
  chmod 700 "$dir/munge"
  local node
  node=$(hostname -s)
  local user
  user=$(id -un)
  local cpus
  cpus=$(nproc)
  read -r ctld_port slurmd_port < <(_slurm_local_ports)

  # munge: its own key and socket (munged refuses group/world-writable paths).
  dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
  chmod 400 "$dir/munge/munge.key"
  munged --force --key-file="$dir/munge/munge.key" --socket="$dir/munge/munge.socket" \
    --pid-file="$dir/munge/munged.pid" --log-file="$dir/munged.log" \
    --seed-file="$dir/munge/munged.seed"
  _slurm_local_wait 10 munged test -S "$dir/munge/munge.socket" || return 1

  cat >"$dir/slurm.conf" <<EOF
ClusterName=isaclocal
SlurmctldHost=$node(127.0.0.1)
SlurmUser=$user
SlurmdUser=root
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
AuthType=auth/munge
AuthInfo=socket=$dir/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
ReturnToService=2
SchedulerType=sched/backfill
MinJobAge=600
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=local Nodes=$node Default=YES MaxTime=INFINITE State=UP OverSubscribe=NO
EOF
  export SLURM_CONF="$dir/slurm.conf"
  slurmctld -i -f "$SLURM_CONF" || return 1
  _slurm_local_wait 20 slurmctld scontrol ping || return 1
  slurmd -f "$SLURM_CONF" -N "$node" || return 1
  _slurm_local_wait 30 "slurmd (node $node idle)" \
    bash -c "sinfo -h -N -o '%T' | grep -qx idle" || return 1
}

_slurm_local_kill() {  # _slurm_local_kill PIDFILE
  [[ -f "$1" ]] || return 0
  local pid
  pid=$(cat "$1" 2>/dev/null) || return 0
  [[ -n "$pid" ]] || return 0
  kill "$pid" 2>/dev/null || return 0
  for ((i = 0; i < 50; ++i)); do
    kill -0 "$pid" 2>/dev/null || return 0
    sleep 0.1
  done
  kill -9 "$pid" 2>/dev/null || true
}

slurm_local_stop() {
  [[ -n "${SLURM_LOCAL_DIR:-}" ]] || return 0
  if [[ -n "${SLURM_CONF:-}" ]]; then  # no job outlives the test
    scancel --quiet --full -u "$(id -un)" 2>/dev/null || true
  fi
  _slurm_local_kill "$SLURM_LOCAL_DIR/slurmd.pid"
  _slurm_local_kill "$SLURM_LOCAL_DIR/slurmctld.pid"
  _slurm_local_kill "$SLURM_LOCAL_DIR/munge/munged.pid"
}
