#!/bin/bash
# A Slurm job that runs its arguments as one command (an argument vector: nothing is re-parsed
# by a shell), e.g. a sweep as a job array of 3 shards, then its merge (docs/CLUSTER.md):
#
#   job=$(sbatch --parsable --array=1-3 scripts/slurm_job.sh build/release/app/isac sweep ... --out DIR)
#   sbatch --dependency=afterok:$job scripts/slurm_job.sh build/release/app/isac merge \
#     DIR/sweep-shard-{1..3}-of-3.csv --out DIR
#
# isac sweep takes its shard from the array task (SLURM_ARRAY_TASK_ID/_MIN/_MAX). Exit 3 of
# isac (completed with solver failures, counted in the CSV) counts as success so that the
# jobs after it (afterok) run; any other failure fails the job.
"$@"
rc=$?
if [ "$rc" -eq 3 ]; then
  echo "exit 3: solver failures, counted in the results"
  rc=0
fi
exit "$rc"
