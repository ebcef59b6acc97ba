#!/usr/bin/env bash
# slurm-local.sh — a real one-node SLURM cluster on this machine, for landvar's cluster tests.
#
# Debian's slurm-wlm packages (slurmctld, slurmd, slurmdbd), munge, and MariaDB for job accounting
# (so `sacct` works, which the Snakemake SLURM executor plugin uses for job status). Made for a
# Debian 12 machine where we are root and nothing starts services (no systemd; policy-rc.d
# forbids init scripts): every daemon is started here by hand and stopped by its PID file.
#
#   bash tests/cluster/slurm-local.sh install   apt-get install what is missing (apt-get update first)
#   bash tests/cluster/slurm-local.sh start     write the config for THIS host, start the daemons
#   bash tests/cluster/slurm-local.sh verify    node idle? a batch job (with an srun step) COMPLETED in sacct?
#   bash tests/cluster/slurm-local.sh up        install + start + verify
#   bash tests/cluster/slurm-local.sh status    daemons and node state; exit 0 all up, 1 some, 3 none
#   bash tests/cluster/slurm-local.sh stop      cancel jobs, stop every daemon by PID (never by name)
#
# Every subcommand is idempotent: `up` twice changes nothing the second time (it only re-verifies),
# `stop` with nothing running succeeds. Each run prints how long each phase took.
#
# Environment (all optional):
#   LANDVAR_SLURM_CLUSTER    ClusterName (default: landvar)
#   LANDVAR_SLURM_PARTITION  name of the single, default partition (default: local)
#   LANDVAR_SLURM_FORCE=1    overwrite an /etc/slurm/slurm.conf that this script did not write
set -euo pipefail
export LC_ALL=C DEBIAN_FRONTEND=noninteractive
export PATH="/usr/sbin:/usr/bin:/sbin:/bin:${PATH:-}"

CLUSTER="${LANDVAR_SLURM_CLUSTER:-landvar}"
PARTITION="${LANDVAR_SLURM_PARTITION:-local}"
PACKAGES=(munge slurm-client slurmctld slurmd slurmdbd mariadb-server)
MARKER="# written by landvar tests/cluster/slurm-local.sh"

CONF=/etc/slurm/slurm.conf
DBDCONF=/etc/slurm/slurmdbd.conf
LOGDIR=/var/log/slurm
STATEDIR=/var/lib/slurm
# slurmctld's saved state (queue, node states, the next job id) lives beside the accounting
# records of its cluster, so one directory per ClusterName: a fresh state for a cluster that is
# already in the database would restart job ids at 1, and sacct would then find two job 1s.
# (slurmctld also refuses to start on the state of another ClusterName.)
CTLD_STATE=$STATEDIR/slurmctld-$CLUSTER
LOCK=/run/landvar-slurm-local.lock
MYSQL_SOCK=/run/mysqld/mysqld.sock
APT_LOG=/var/log/landvar-slurm-apt.log

# daemon name -> PID file. The name is also the process's /proc/PID/comm, which is checked
# before a PID is trusted (a stale PID file may name an unrelated, later process).
declare -A PIDFILE=(
  [munged]=/run/munge/munged.pid
  [mariadbd]=/run/mysqld/mysqld.pid
  [slurmdbd]=/run/slurmdbd.pid
  [slurmctld]=/run/slurmctld.pid
  [slurmd]=/run/slurmd.pid
)
START_ORDER=(munged mariadbd slurmdbd slurmctld slurmd)

# ------------------------------------------------------------------------------------ helpers
log() { printf '[slurm-local %(%H:%M:%S)T] %s\n' -1 "$*" >&2; }
die() { log "ERROR: $*"; exit 1; }

# Phase timing: `timed NAME CMD...` runs CMD and records its wall time; the table is printed at
# exit, also after a failure (the failing phase is marked), so a slow or broken phase shows in CI.
# CMD runs outside any `||`/`if` so that `set -e` still holds inside it.
PHASES=()
CUR_PHASE=""
CUR_T0=0
now_us() { echo "${EPOCHREALTIME/./}"; }
T_START=$(now_us)
fmt_s() { printf '%d.%d' $(($1 / 1000000)) $((($1 % 1000000) / 100000)); }
timed() {
  CUR_PHASE=$1
  CUR_T0=$(now_us)
  shift
  "$@"
  PHASES+=("$CUR_PHASE $(($(now_us) - CUR_T0))")
  CUR_PHASE=""
}
print_times() {
  local rc=$? p
  [ -n "$CUR_PHASE" ] && PHASES+=("$CUR_PHASE(FAILED) $(($(now_us) - CUR_T0))")
  [ ${#PHASES[@]} -gt 0 ] || return 0
  {
    echo "[slurm-local] phase times (s):"
    for p in "${PHASES[@]}"; do
      printf '[slurm-local]   %-17s %6s\n' "${p%% *}" "$(fmt_s "${p##* }")"
    done
    printf '[slurm-local]   %-17s %6s  (exit %d)\n' total "$(fmt_s $(($(now_us) - T_START)))" "$rc"
  } >&2
}
trap print_times EXIT

# wait_for SECONDS CMD...: poll CMD every 0.25 s until it succeeds
wait_for() {
  local deadline=$(($(now_us) + $1 * 1000000))
  shift
  until "$@" >/dev/null 2>&1; do
    [ "$(now_us)" -lt "$deadline" ] || return 1
    sleep 0.25
  done
}

# pid_of NAME: print the PID of the running daemon NAME, or fail
pid_of() {
  local pf=${PIDFILE[$1]} pid
  [ -s "$pf" ] || return 1
  read -r pid <"$pf" || return 1
  [[ "$pid" =~ ^[0-9]+$ ]] && [ "$(cat "/proc/$pid/comm" 2>/dev/null)" = "$1" ] || return 1
  echo "$pid"
}
is_running() { pid_of "$1" >/dev/null; }

# stop_daemons NAME...: TERM each running daemon by the PID in its PID file, then wait up to 30 s
# for each; KILL only that PID if it ignored TERM. Daemons named together stop concurrently.
stop_daemons() {
  local name pid pids=()
  for name in "$@"; do
    if pid=$(pid_of "$name"); then
      log "$name: stopping PID $pid"
      kill -TERM "$pid" 2>/dev/null || true
      pids+=("$name:$pid")
    fi
  done
  for name in "${pids[@]}"; do
    pid=${name#*:}
    name=${name%%:*}
    if ! wait_for 30 sh -c "! kill -0 $pid"; then
      log "$name: PID $pid ignored TERM for 30 s, sending KILL"
      kill -KILL "$pid" 2>/dev/null || true
      wait_for 5 sh -c "! kill -0 $pid" || die "$name: PID $pid survived KILL"
    fi
  done
  for name in "$@"; do rm -f "${PIDFILE[$name]}"; done
}

# Daemons get a clean environment (not the caller's venv, PYTHONPATH, …), their own session,
# and none of our file descriptors: a caller that reads our output through a pipe (pytest's
# subprocess.run) would otherwise wait for EOF until the daemons exit, and a daemon holding fd 9
# would hold the lock below for its lifetime.
# `launch` waits for a daemon that forks itself into the background (so a start-up error is
# an exit code); `launch_bg` is for one that does not: `setsid -f` forks it off. (Not `launch &`:
# that leaves a subshell, holding fd 9, waiting for the daemon.)
launch() {
  local name=$1
  shift
  env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin LC_ALL=C setsid "$@" \
    </dev/null >>"$LOGDIR/$name.stdout.log" 2>&1 9>&-
}
launch_bg() {
  local name=$1
  shift
  env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin LC_ALL=C setsid -f "$@" \
    </dev/null >>"$LOGDIR/$name.stdout.log" 2>&1 9>&-
}

# write_if_changed FILE MODE OWNER: stdin -> FILE; succeeds only if the content changed
write_if_changed() {
  local f=$1 tmp
  tmp=$(mktemp "$f.XXXXXX")
  cat >"$tmp"
  chmod "$2" "$tmp"
  chown "$3" "$tmp"
  if [ -f "$f" ] && cmp -s "$tmp" "$f"; then
    rm -f "$tmp"
    return 1
  fi
  mv -f "$tmp" "$f"
}

missing_packages() {
  local p
  for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}\n' "$p" 2>/dev/null | grep -qx 'install ok installed' || echo "$p"
  done
}

node_name() { local n; n=$(uname -n); echo "${n%%.*}"; } # slurmd's NodeName is the short hostname
node_state() { timeout 15 sinfo -h -n "$(node_name)" -o %T 2>/dev/null; }
node_idle() { node_state | grep -Eqx 'idle|mixed|allocated'; }

# ------------------------------------------------------------------------------------ install
do_install() {
  local missing
  mapfile -t missing < <(missing_packages)
  if [ ${#missing[@]} -eq 0 ]; then
    log "install: all packages already installed"
  else
    log "install: apt-get update; apt-get install ${missing[*]}"
    # DPkg::Lock::Timeout: wait for another apt run on this machine instead of failing at once
    {
      apt-get -o DPkg::Lock::Timeout=300 update -qq &&
        apt-get -o DPkg::Lock::Timeout=300 install -y -qq --no-install-recommends "${missing[@]}"
    } >"$APT_LOG" 2>&1 || {
      tail -n 30 "$APT_LOG" >&2
      die "apt-get failed (full log: $APT_LOG)"
    }
  fi
  dpkg-query -W -f='[slurm-local]   ${Package} ${Version}\n' "${PACKAGES[@]}" >&2
}

# ------------------------------------------------------------------------------------ configure
CONF_CHANGED=0
DBDCONF_CHANGED=0
do_configure() {
  local node hw cpus mem kv
  [ -z "$(missing_packages)" ] || die "packages missing: $(missing_packages | tr '\n' ' ')— run '$0 install'"
  if [ -f "$CONF" ] && ! grep -qF "$MARKER" "$CONF" && [ "${LANDVAR_SLURM_FORCE:-0}" != 1 ]; then
    die "$CONF was not written by this script; set LANDVAR_SLURM_FORCE=1 to overwrite it"
  fi

  # The node as slurmd itself detects it: a node configured with more CPUs or memory than
  # slurmd finds is drained ("Low RealMemory"), so read both from `slurmd -C`, at every start.
  node=$(node_name)
  hw=$(slurmd -C | head -n 1)
  for kv in $hw; do
    case $kv in
      CPUs=*) cpus=${kv#CPUs=} ;;
      RealMemory=*) mem=${kv#RealMemory=} ;;
    esac
  done
  [[ "${cpus:-}" =~ ^[0-9]+$ && "${mem:-}" =~ ^[0-9]+$ ]] || die "cannot parse 'slurmd -C': $hw"
  # leave 10 % of the memory to the daemons and the OS
  mem=$((mem * 9 / 10))

  install -d -o slurm -g slurm -m 755 "$STATEDIR" "$CTLD_STATE" "$LOGDIR"
  install -d -o root -g root -m 755 "$STATEDIR/slurmd" /etc/slurm
  # /run is a tmpfs emptied at boot and there is no systemd-tmpfiles to recreate these
  install -d -o munge -g munge -m 755 /run/munge
  install -d -o mysql -g mysql -m 755 /run/mysqld

  if write_if_changed "$CONF" 644 root:root <<EOF; then
$MARKER — regenerated at every start
# One node, this host, reached over loopback. No cgroups (none usable without systemd here), so
# processes are tracked through /proc and tasks are not bound to CPUs.
ClusterName=$CLUSTER
SlurmctldHost=$node(127.0.0.1)
SlurmUser=slurm
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
StateSaveLocation=$CTLD_STATE
SlurmdSpoolDir=$STATEDIR/slurmd
SlurmctldPidFile=${PIDFILE[slurmctld]}
SlurmdPidFile=${PIDFILE[slurmd]}
SlurmctldLogFile=$LOGDIR/slurmctld.log
SlurmdLogFile=$LOGDIR/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
MailProg=/bin/true
# CPUs and memory are the consumables, so small jobs share the node. A job that names no memory
# gets DefMemPerCPU per CPU rather than the whole node (which would serialise all jobs).
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
DefMemPerCPU=512
# Accounting through slurmdbd, so sacct answers (Snakemake's SLURM plugin polls sacct by default).
AccountingStorageType=accounting_storage/slurmdbd
AccountingStorageHost=localhost
JobAcctGatherType=jobacct_gather/linux
JobAcctGatherFrequency=30
JobCompType=jobcomp/none
# Also record each job's comment (the Snakemake plugin writes rule_<rule>_wildcards_<values>
# there), its batch script and its environment, so that sacct -o Comment, sacct -B -j ID and
# sacct --env-vars -j ID show which rule a job ran, with which interpreter and environment.
AccountingStoreFlags=job_comment,job_env,job_script
# Finished jobs stay visible to squeue/scontrol for 300 s (the plugin's squeue status mode needs
# MinJobAge >= 3 x its first-poll delay).
MinJobAge=300
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
KillWait=5
Waittime=0
# Read from this machine by 'slurmd -C' when this file was written.
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=$PARTITION Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
    CONF_CHANGED=1
    log "configure: wrote $CONF (node $node, $cpus CPUs, RealMemory=$mem MiB)"
  fi

  # slurmdbd refuses a config that is not mode 600 and owned by SlurmUser. No database password:
  # MariaDB's unix_socket plugin lets the OS user slurm in as DB user slurm, over the socket only.
  if write_if_changed "$DBDCONF" 600 slurm:slurm <<EOF; then
$MARKER
AuthType=auth/munge
DbdHost=localhost
DbdAddr=127.0.0.1
SlurmUser=slurm
LogFile=$LOGDIR/slurmdbd.log
PidFile=${PIDFILE[slurmdbd]}
StorageType=accounting_storage/mysql
StorageHost=localhost
StorageUser=slurm
StorageLoc=slurm_acct_db
EOF
    DBDCONF_CHANGED=1
    log "configure: wrote $DBDCONF"
  fi

  # The munge package's postinst makes a key; make one if it is missing. munged insists on
  # these owners and modes.
  if [ ! -s /etc/munge/munge.key ]; then
    log "configure: creating /etc/munge/munge.key"
    mungekey --create --keyfile=/etc/munge/munge.key
  fi
  chown munge:munge /etc/munge /etc/munge/munge.key
  chmod 700 /etc/munge
  chmod 400 /etc/munge/munge.key
}

# ------------------------------------------------------------------------------------ start
start_munged() {
  is_running munged && return 0
  rm -f "${PIDFILE[munged]}" /run/munge/munge.socket.2 /run/munge/munge.socket.2.lock
  # munged refuses to run as root (without --force); it daemonizes itself
  launch munged runuser -u munge -- /usr/sbin/munged
  wait_for 15 sh -c 'munge -n | unmunge' || die "munged did not come up (see /var/log/munge/munged.log)"
}

mariadb_sql() { timeout 30 mariadb --socket="$MYSQL_SOCK" --connect-timeout=5 -e "$1"; }

start_mariadbd() {
  if ! is_running mariadbd; then
    rm -f "${PIDFILE[mariadbd]}"
    if [ ! -d /var/lib/mysql/mysql ]; then
      log "start: initialising /var/lib/mysql"
      mariadb-install-db --user=mysql --datadir=/var/lib/mysql --skip-test-db \
        >>"$LOGDIR/mariadb-install-db.log" 2>&1 || die "mariadb-install-db failed (see $LOGDIR)"
    fi
    # Unix socket only (no TCP port), a small buffer pool (slurmdbd then logs a harmless
    # "not recommended values"), no binary log. mariadbd does not daemonize itself.
    launch_bg mariadbd /usr/sbin/mariadbd --user=mysql --skip-networking --socket="$MYSQL_SOCK" \
      --pid-file="${PIDFILE[mariadbd]}" --innodb-buffer-pool-size=64M --skip-log-bin
    wait_for 60 mariadb-admin --socket="$MYSQL_SOCK" --connect-timeout=2 ping ||
      die "mariadbd did not come up (see $LOGDIR/mariadbd.stdout.log)"
    wait_for 10 is_running mariadbd || die "mariadbd wrote no PID file"
  fi
  # root gets in through unix_socket auth (Debian's default)
  mariadb_sql "CREATE USER IF NOT EXISTS 'slurm'@'localhost' IDENTIFIED VIA unix_socket;
               ALTER USER 'slurm'@'localhost' IDENTIFIED VIA unix_socket;
               GRANT ALL ON slurm_acct_db.* TO 'slurm'@'localhost';" ||
    die "could not create the MariaDB user for slurmdbd"
}

sacctmgr_q() { timeout 20 sacctmgr -n -P "$@"; }

start_slurmdbd() {
  if is_running slurmdbd; then
    [ "$DBDCONF_CHANGED" = 1 ] || return 0
    stop_daemons slurmdbd
  fi
  rm -f "${PIDFILE[slurmdbd]}"
  launch slurmdbd /usr/sbin/slurmdbd
  # the first start creates the database tables; sacctmgr answers once that is done
  wait_for 60 sacctmgr_q show cluster || {
    tail -n 20 "$LOGDIR/slurmdbd.log" >&2
    die "slurmdbd does not answer"
  }
  # Register the cluster before slurmctld first connects, so its first jobs are recorded. This
  # also creates account root with user root, so `slurm_account=root` is a valid account.
  if ! sacctmgr_q show cluster format=cluster | grep -qx "$CLUSTER"; then
    timeout 20 sacctmgr -i add cluster "$CLUSTER" >/dev/null || die "sacctmgr add cluster failed"
  fi
}

start_slurmctld() {
  if is_running slurmctld; then
    [ "$CONF_CHANGED" = 1 ] || return 0
    stop_daemons slurmd slurmctld # the node definition changed too
  fi
  rm -f "${PIDFILE[slurmctld]}"
  launch slurmctld /usr/sbin/slurmctld
  wait_for 30 sh -c 'timeout 5 scontrol ping | grep -q UP' || {
    tail -n 20 "$LOGDIR/slurmctld.log" >&2
    die "slurmctld did not come up"
  }
}

start_slurmd() {
  if ! is_running slurmd; then
    rm -f "${PIDFILE[slurmd]}"
    launch slurmd /usr/sbin/slurmd
  fi
  if ! wait_for 30 node_idle; then
    # a node left DOWN or DRAINED in slurmctld's saved state (e.g. by an earlier config)
    log "start: node is '$(node_state)', resuming it"
    timeout 10 scontrol update nodename="$(node_name)" state=resume || true
    wait_for 20 node_idle || {
      timeout 10 sinfo -R >&2 || true
      tail -n 20 "$LOGDIR/slurmd.log" >&2
      die "node $(node_name) is not idle"
    }
  fi
}

do_start() {
  local d
  timed configure do_configure
  for d in "${START_ORDER[@]}"; do
    timed "$d" "start_$d"
    log "start: $d running (PID $(pid_of "$d"))"
  done
  log "start: cluster '$CLUSTER' up, partition '$PARTITION', node $(node_name) $(node_state)"
}

# ------------------------------------------------------------------------------------ verify
# job_state JOBID SINCE: "State|ExitCode" of a job that ran after SINCE (-S: a job id reused
# after a state reset matches an older job too)
job_state() { timeout 10 sacct -X -n -P -j "$1" -S "$2" -o State,ExitCode 2>/dev/null; }
job_finished() { job_state "$1" "$2" | grep -Eq '^(COMPLETED|FAILED|CANCELLED|TIMEOUT|OUT_OF_ME|NODE_FAIL)'; }

do_verify() {
  local jid state dir since
  node_idle || die "verify: node $(node_name) is '$(node_state)', not idle"
  timeout 15 sinfo >&2
  dir=$(mktemp -d /tmp/landvar-slurm-verify.XXXXXX)
  since=$(date -d '-1 sec' +%Y-%m-%dT%H:%M:%S)
  # A batch job that also launches a job step (srun), as the Snakemake plugin's jobs do. Its end
  # is polled in sacct every 0.25 s rather than with `sbatch --wait`, which sleeps 2 s and then
  # 8 s: a job that takes just over 2 s (typical right after slurmctld starts) cost 10 s.
  # shellcheck disable=SC2016 # $SLURM_JOB_ID is expanded inside the job
  jid=$(timeout 30 sbatch --parsable --job-name=landvar-verify -t 2 --mem=64 \
    -D "$dir" -o "$dir/out" --wrap 'srun -n1 hostname; echo "job=$SLURM_JOB_ID"') ||
    die "verify: sbatch failed"
  jid=${jid%%;*}
  # the record reaches slurmdbd a moment after the job ends
  wait_for 90 job_finished "$jid" "$since" ||
    die "verify: job $jid not finished after 90 s: $(job_state "$jid" "$since")"
  state=$(job_state "$jid" "$since")
  [ "$state" = "COMPLETED|0:0" ] || die "verify: job $jid ended as '$state' in sacct: $(cat "$dir/out")"
  grep -qx "job=$jid" "$dir/out" || die "verify: job $jid wrote no output"
  rm -rf "$dir"
  timeout 15 sacct -j "$jid" -S "$since" -o JobID,JobName%16,Partition,State,ExitCode,NodeList >&2
  log "verify: OK (node idle; job $jid COMPLETED in sacct)"
}

# ------------------------------------------------------------------------------------ status/stop
do_status() {
  local d pid up=0
  for d in "${START_ORDER[@]}"; do
    if pid=$(pid_of "$d"); then
      echo "$d running (PID $pid)"
      up=$((up + 1))
    else echo "$d stopped"; fi
  done
  if is_running slurmctld; then echo "node $(node_name): $(node_state)"; fi
  [ "$up" -eq ${#START_ORDER[@]} ] && return 0
  [ "$up" -eq 0 ] && return 3
  return 1
}

do_stop() {
  local d ids
  # Jobs outlive slurmd (their slurmstepd keeps running), so cancel them while slurmctld is up.
  if is_running slurmctld; then
    ids=$(timeout 15 squeue -h -o %A 2>/dev/null | tr '\n' ' ') || ids=""
    if [ -n "${ids// /}" ]; then
      log "stop: cancelling jobs $ids"
      # shellcheck disable=SC2086
      timeout 15 scancel $ids || true
      # shellcheck disable=SC2016 # expanded by sh, at each poll
      wait_for 20 sh -c '[ -z "$(timeout 5 squeue -h -o %A)" ]' || log "stop: jobs still listed"
    fi
  fi
  # slurmd and slurmctld together, then the accounting daemon (slurmctld may still hand it job
  # records while it shuts down), then the database and munge
  timed slurm stop_daemons slurmd slurmctld
  timed slurmdbd stop_daemons slurmdbd
  timed mariadb+munge stop_daemons mariadbd munged
  log "stop: all daemons stopped"
}

# ------------------------------------------------------------------------------------ main
[ "$(id -u)" -eq 0 ] || die "must run as root"
cmd=${1:-}
case $cmd in
  install | start | verify | up | stop | status) ;;
  *)
    echo "usage: $0 install|start|verify|up|stop|status" >&2
    exit 2
    ;;
esac
if [ "$cmd" != status ]; then
  # one instance at a time: two concurrent starts would race on PID files and configs
  exec 9>"$LOCK"
  flock -w 120 9 || die "another slurm-local.sh holds $LOCK"
fi
case $cmd in
  install) timed install do_install ;;
  start) do_start ;;
  verify) timed verify do_verify ;;
  up)
    timed install do_install
    do_start
    timed verify do_verify
    ;;
  stop) do_stop ;;
  status) do_status ;;
esac
