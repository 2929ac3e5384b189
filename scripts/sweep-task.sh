#!/bin/sh
# One Slurm task of a hazard sweep (submitted by scripts/sweep-slurm.sh; docs/sweep.md).
#   sweep-task.sh run TODO CHUNK MAKE-COMMAND...   task $SLURM_ARRAY_TASK_ID: scenarios of lines
#                                                  k*CHUNK+1 .. (k+1)*CHUNK of TODO, one by one
#   sweep-task.sh merge MAKE-COMMAND...            the merge
# A scenario that fails does not stop the others of the chunk; the task then exits 1 (so the
# merge, afterok, does not start) and names it.
set -u
mode=${1:-}
shift || true
case "$mode" in
  run)
    todo=$1 chunk=$2
    shift 2
    k=${SLURM_ARRAY_TASK_ID:?sweep-task: not in a Slurm array job}
    first=$((k * chunk + 1)) last=$(((k + 1) * chunk))
    failed=
    for id in $(sed -n "${first},${last}p" "$todo"); do
      echo "sweep-task: $id on $(hostname) at $(date -u +%H:%M:%S)"
      "$@" SCHEDULER=local "sweep-run-$id" || failed="$failed $id"
    done
    if [ -n "$failed" ]; then
      echo "sweep-task: failed:$failed (their logs: <runs>/<id>/log)" >&2
      exit 1
    fi
    ;;
  merge)
    exec "$@" SCHEDULER=local sweep-merge
    ;;
  *)
    echo "sweep-task: expected 'run TODO CHUNK MAKE...' or 'merge MAKE...'" >&2
    exit 2
    ;;
esac
