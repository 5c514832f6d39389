# shellcheck shell=bash
# For the tests that run a documented Slurm recipe as written (to be sourced after cluster.sh):
#
#   recipe_extract DOC MARKER "REGION=... LEVELS=... SHARDS=..." WORK TASK
#       the block between <!-- MARKER:begin --> and <!-- MARKER:end --> of DOC, its one
#       REGION= line replaced by the given one, as WORK/recipe.sh; and WORK/resubmit.sh, the
#       same with --array=TASK appended to its sbatch command (sbatch takes the last --array,
#       which is how the documents say to resubmit one task);
#   recipe_submit SCRIPT        runs SCRIPT in WORK, prints the id of the job it submitted;
#   recipe_expect_state JOB TASK STATE
#   recipe_cancel_midway JOB TASK TASKS CHECK
#       waits (120 s at most) until the command CHECK succeeds while task TASK of JOB runs,
#       cancels that task, waits for the job, and expects TASK CANCELLED and each other of the
#       TASKS tasks COMPLETED;
#
# Each fails the test through `fail MESSAGE`, which the test defines.

_recipe_work=""

recipe_extract() {
  local doc=$1 marker=$2 region_line=$3 task=$5 recipe region_re doc_region_line
  _recipe_work=$4
  [ -r "$doc" ] || fail "no $doc"
  recipe=$(awk -v begin="<!-- $marker:begin -->" -v end="<!-- $marker:end -->" '
              $0 == end { inside = 0 }
              inside && !/^```/ { print }
              $0 == begin { inside = 1 }' "$doc")
  [ -n "$recipe" ] || fail "no $marker block in $doc"
  region_re='^(export )?REGION='
  [ "$(grep -cE "$region_re" <<<"$recipe")" -eq 1 ] || fail "the recipe in $doc has no single REGION= line"
  doc_region_line=$(grep -E "$region_re" <<<"$recipe")
  # Replacing the values is safe only while the line assigns just these three.
  [[ "$doc_region_line" =~ ^(export\ )?REGION=[^[:space:]]+\ LEVELS=[^[:space:]]+\ SHARDS=[^[:space:]]+[[:space:]]*$ ]] ||
    fail "the recipe's REGION line changed shape ('$doc_region_line'); update this test"
  region_line=${BASH_REMATCH[1]}$region_line
  recipe=${recipe/"$doc_region_line"/"$region_line"}
  echo "note: running the recipe of $doc with '$region_line' in place of '$doc_region_line' (the only change)"
  printf '%s\n' "$recipe" >"$_recipe_work/recipe.sh"
  awk -v extra=" --array=$task" '
    /^sbatch / { in_sbatch = 1 }
    { line = $0 }
    in_sbatch && !/\\$/ { line = line extra; in_sbatch = 0; appended++ }
    { print line }
    END { exit appended == 1 ? 0 : 1 }' "$_recipe_work/recipe.sh" >"$_recipe_work/resubmit.sh" ||
    fail "the recipe in $doc has no single sbatch command"
  sed 's/^/    /' "$_recipe_work/recipe.sh"
}

recipe_submit() {
  local out
  out=$(cd "$_recipe_work" && bash -e "$1" 2>&1) || fail "the recipe failed: $out"
  echo "$out" >&2
  [[ "$out" =~ Submitted\ batch\ job\ ([0-9]+) ]] || fail "no job id in sbatch's output: $out"
  echo "${BASH_REMATCH[1]}"
}

recipe_expect_state() {
  local state
  state=$(slurm_task_state "$1" "$2") || fail "no state for task $2 of job $1"
  echo "task $2: $state"
  [ "$state" = "$3" ] || fail "task $2 of job $1 is $state, not $3"
}

recipe_cancel_midway() {
  local job=$1 task=$2 tasks=$3 check=$4 deadline=$((SECONDS + 120)) t
  until "$check"; do
    [ -n "$(squeue -h --jobs="$job" -o %i 2>/dev/null)" ] ||
      fail "task $task ended ($(slurm_task_state "$job" "$task" || true)) before it could be cancelled"
    ((SECONDS < deadline)) || fail "task $task of job $job did nothing to cancel in 120 s"
    sleep 0.1
  done
  scancel "${job}_$task"
  slurm_wait "$job" 300 || fail "job $job did not finish"
  for ((t = 0; t < tasks; t++)); do
    if [ "$t" -eq "$task" ]; then
      recipe_expect_state "$job" "$t" CANCELLED
    else
      recipe_expect_state "$job" "$t" COMPLETED
    fi
  done
}
