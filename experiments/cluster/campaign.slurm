#!/bin/bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The paper's campaign (experiments/paper/campaign.toml, `demcal campaign`) as a Slurm array: array
# task K of N runs every N-th ensemble of the campaign (`--shard K/N`: the cases and scaling factors
# are independent, each with its own precision rule), each task on the cores of its node (its
# realisations side by side, or across MPI ranks if the task has several). Task 0 also runs the
# angle-of-repose calibration. When every task has finished, one more job writes the report from
# what they left in the shared output folder (`--report-only`, below). Submit from the repository
# root; the output folder must be on a file system every node sees:
#   jid=$(sbatch --parsable experiments/cluster/campaign.slurm)
#   sbatch --dependency=afterok:$jid --wrap "./build/release/demcal campaign experiments/paper/campaign.toml -o out/paper --report-only"
# A task killed (time limit, node failure) is resubmitted as it is: its finished realisations are
# read back and an interrupted one continues from its checkpoints
#   sbatch --array=3 experiments/cluster/campaign.slurm
# With 6 cases and 4 x 3 scaling factors there are 18 ensembles: --array=0-17 gives each its own node.
#SBATCH --job-name=demcal-campaign
#SBATCH --array=0-17
#SBATCH --nodes=1
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=8
#SBATCH --time=12:00:00
#SBATCH --output=demcal-campaign-%A_%a.out
set -euo pipefail
config=${1:-experiments/paper/campaign.toml}
out=${2:-out/paper}
shards=${SLURM_ARRAY_TASK_COUNT:-18}
export OMP_NUM_THREADS=1  # the campaign's threads_per_realisation; slots = the task's cores
./build/release/demcal campaign "$config" -o "$out" --shard "${SLURM_ARRAY_TASK_ID:-0}/$shards"
