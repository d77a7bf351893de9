#!/bin/bash
# An optimiser study as a Slurm batch job: one MPI rank per node, each simulating in a worker
# process per CPU it was given; rank 0 runs the GA or NSGA-II and writes OUT.
#
#   sbatch scripts/slurm-study.sh OUT --fmu /shared/seat.fmu [optimiser arguments ...]
#
# Resubmitting the same command (or Slurm requeueing the job after a lost node) resumes
# from OUT's last checkpoint: a run already begun in OUT is continued with `--resume OUT`
# and its own settings, whatever else the command line says. Options of sbatch override the
# #SBATCH lines below (`sbatch --nodes=8 --time=1-0 scripts/slurm-study.sh ...`).
#
# OPTIMISER: the optimiser built with `cargo build --release -p optimiser --features mpi`
# (default: target/release/optimiser below the submit directory); every node runs it from
# the same path, so it sits on a shared file system, as does the FMU unless
# --mpi-send-fmu is given. OUT needs to be writable by the first node and to outlive the job.
# SRUN_MPI: srun's --mpi plugin (default pmix; Debian's OpenMPI is built for PMIx).
#SBATCH --job-name=seat-study
#SBATCH --nodes=4
#SBATCH --ntasks-per-node=1
#SBATCH --cpus-per-task=32
#SBATCH --time=04:00:00
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=%x-%j.out
set -euo pipefail
[ $# -ge 1 ] || {
  echo "usage: sbatch $0 OUT [optimiser arguments ...]" >&2
  exit 2
}
out=$1
shift
optimiser=${OPTIMISER:-$SLURM_SUBMIT_DIR/target/release/optimiser}
threads=${SLURM_CPUS_PER_TASK:-1}
if [ -f "$out/run.json" ]; then
  args=(--resume "$out" --engine mpi --threads "$threads")
else
  args=(--engine mpi --threads "$threads" --out "$out" "$@")
fi
echo "slurm-study: job ${SLURM_JOB_ID:-?} (restart ${SLURM_RESTART_COUNT:-0}) on" \
  "${SLURM_JOB_NODELIST:-?}: ${SLURM_NTASKS:-?} ranks, $threads worker(s) each"
rc=0
# Or: mpirun "$optimiser" "${args[@]}" (OpenMPI reads the allocation). Nodes without a
# shared file system: add --bcast=/var/tmp/optimiser-$SLURM_JOB_ID to srun (Slurm copies the
# executable to every node first) and give the optimiser --mpi-send-fmu (rank 0 sends the FMU).
srun --mpi="${SRUN_MPI:-pmix}" --kill-on-bad-exit=1 "$optimiser" "${args[@]}" || rc=$?
echo "slurm-study: the optimiser ended with exit code $rc"
exit $rc
