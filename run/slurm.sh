#!/bin/bash
# A Slurm batch job for piernik-mpi: 4 nodes x 32 ranks, one rank per core.
#
#   sbatch run/slurm.sh run/sedov/problem.toml [--set KEY=VALUE ...]
#   sbatch run/slurm.sh run/sedov/problem.toml --restart out/sedov/sedov_0007.res   # continue
#
# The domain is cut into blocks (domain.blocks, or chosen by the code: as many blocks as
# ranks, as close to cubes as the cell counts allow). One block per rank is the fastest for
# the fluid sweeps (fewest ghost cells); several per rank balance particles or uneven work.
# Ranks must not exceed the blocks (refused with exit code 2 before anything is written).
#
# Two minutes before the time limit Slurm sends SIGUSR1 to every task (--signal): the run
# finishes its step, writes a checkpoint DIR/<name>_NNNN.res, prints the command that
# continues it, and exits 0. A checkpoint continues on any number of ranks, to the same bits.
# Set output.checkpoint_dt in the problem for regular checkpoints as well (a node failure
# loses only the work since the last one); time.wall_limit does the same without a signal.
#SBATCH --job-name=piernik
#SBATCH --nodes=4
#SBATCH --ntasks-per-node=32
#SBATCH --cpus-per-task=1
#SBATCH --time=24:00:00
#SBATCH --signal=USR1@120
#SBATCH --output=piernik-%j.log
set -euo pipefail
problem=${1:?usage: sbatch run/slurm.sh PROBLEM.toml [--set KEY=VALUE ...] [--restart FILE]}
shift
# One output folder for the whole series of jobs of this problem.
out=${PIERNIK_OUT:-out/$(basename "$(dirname "$problem")")}
# One thread per rank; ranks pinned to cores.
export OMP_NUM_THREADS=1
# Resolve and check the set-up first (fast, on one rank): bad input fails here with exit 2.
srun --ntasks=1 --nodes=1 piernik-mpi "$problem" --check "$@"
srun --cpu-bind=cores piernik-mpi "$problem" -o "$out" "$@"
# summary.json says why the run ended: "t_end"/"max_steps" (done) or "SIGUSR1" etc. with
# "checkpoint": resubmit with --restart <that file> to go on.
