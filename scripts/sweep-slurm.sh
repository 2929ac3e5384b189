#!/bin/sh
# Submits a hazard sweep to Slurm (docs/sweep.md); run by `make -f Makefile.pipeline SITE=...
# SCHEDULER=slurm sweep`, which has built the shared inputs first.
#   sweep-slurm.sh --bin BIN --table scenarios.csv --runs RUNS --dir SLURMDIR [--chunk C]
#                  [--throttle M] [--name NAME] [--sbatch-opts 'OPTS'] -- MAKE-COMMAND...
# The scenarios not done yet (no RUNS/<id>/done) are listed in SLURMDIR/todo-<stamp>.txt and
# submitted as one array job (task k runs lines k*C+1 .. (k+1)*C of the list, each by
# MAKE-COMMAND SCHEDULER=local sweep-run-<id>; at most M tasks at once), and the merge
# (MAKE-COMMAND sweep-merge) as a job that starts after every task succeeded (afterok).
# Task logs: SLURMDIR/task-<job>_<task>.out; each scenario's own log: RUNS/<id>/log.
# Submitting again submits only what is still missing.
set -eu
bin=build/bin chunk=1 throttle= name=sweep sbatch_opts= table= runs= dir=
while [ $# -gt 0 ]; do
  case "$1" in
    --bin) bin=$2; shift 2 ;;
    --table) table=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    --dir) dir=$2; shift 2 ;;
    --chunk) chunk=$2; shift 2 ;;
    --throttle) throttle=$2; shift 2 ;;
    --name) name=$2; shift 2 ;;
    --sbatch-opts) sbatch_opts=$2; shift 2 ;;
    --) shift; break ;;
    -h|--help) sed -n '2,13p' "$0"; exit 0 ;;
    *) echo "sweep-slurm: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[ -n "$table" ] && [ -n "$runs" ] && [ -n "$dir" ] && [ $# -gt 0 ] || { echo "sweep-slurm: --table, --runs, --dir and -- MAKE-COMMAND are required" >&2; exit 2; }
case "$chunk" in ''|*[!0-9]*|0) echo "sweep-slurm: --chunk must be a whole number >= 1, got '$chunk'" >&2; exit 2 ;; esac
case "$throttle" in *[!0-9]*|0) echo "sweep-slurm: --throttle must be a whole number >= 1, got '$throttle'" >&2; exit 2 ;; esac
command -v sbatch > /dev/null || { echo "sweep-slurm: sbatch not found: is this a Slurm login node? (or SCHEDULER=local)" >&2; exit 1; }
mkdir -p "$dir"
stamp=$(date +%Y%m%d-%H%M%S)-$$
todo=$dir/todo-$stamp.txt
"$bin/dda-sweep" status "$table" --runs "$runs" --todo "$todo"
n=$(wc -l < "$todo")
# The tasks run their own make: not inside this one's jobserver.
unset MAKEFLAGS MFLAGS MAKELEVEL MAKEOVERRIDES || true
here=$(pwd)
dep=
if [ "$n" -gt 0 ]; then
  chunks=$(( (n + chunk - 1) / chunk ))
  array="0-$((chunks - 1))"
  [ -n "$throttle" ] && array="$array%$throttle"
  # shellcheck disable=SC2086  # SBATCH_OPTS are words
  jid=$(sbatch --parsable --job-name="sweep-$name" --array="$array" --chdir="$here" \
        --output="$dir/task-%A_%a.out" $sbatch_opts scripts/sweep-task.sh run "$todo" "$chunk" "$@")
  jid=${jid%%;*}
  dep=--dependency=afterok:$jid
  echo "sweep: $n scenarios as array job $jid ($chunks tasks of up to $chunk${throttle:+, at most $throttle at once}); list $todo"
else
  jid=
  echo "sweep: every scenario is done; submitting the merge only"
fi
# shellcheck disable=SC2086
mid=$(sbatch --parsable --job-name="sweep-$name-merge" $dep --chdir="$here" --output="$dir/merge-%j.out" \
      $sbatch_opts scripts/sweep-task.sh merge "$@")
mid=${mid%%;*}
echo "array=$jid merge=$mid todo=$todo" >> "$dir/jobs.txt"
echo "sweep: merge job $mid${jid:+ after $jid}; logs in $dir; progress: make ... sweep-status"
