#!/usr/bin/env bash
# Checks that the Slurm recipe in docs/caches.md works as written: on a throwaway one-node
# cluster it runs the recipe's lines (on a smaller region), cancels one task mid-bake, sees the
# merge refuse the incomplete set of shards, resubmits the task as docs/caches.md says, merges,
# verifies, and compares the merged cache with a single bake of the region, row for row.
#
#   tests/slurm/test_slurm_bake.sh PATCHWORK_BINARY
#
# Exits 0 on success, 1 on failure (with the logs), 77 (CTest's skip code) when Slurm, munge or
# the sqlite3 CLI is missing or it is not run as root.
set -euo pipefail

if [ $# -ne 1 ] || [ ! -x "$1" ]; then
  echo "usage: $0 PATCHWORK_BINARY" >&2
  exit 2
fi
binary=$(realpath "$1")
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
recipe_doc=$here/../../docs/caches.md

# The daemons live in sbin, which a CTest environment may leave out of PATH.
PATH=$PATH:/usr/sbin:/sbin
for tool in sbatch squeue scancel scontrol sinfo slurmctld slurmd munged sqlite3; do
  if ! command -v "$tool" >/dev/null; then
    echo "slurm test: skipped: '$tool' not found (needs slurm-wlm, munge and sqlite3)"
    exit 77
  fi
done
# slurmd launches jobs as their submitter, which takes root.
if [ "$EUID" -ne 0 ]; then
  echo "slurm test: skipped: slurmd needs root"
  exit 77
fi
# A Slurm environment around us (say, CTest inside a job) must not steer our sbatch.
while read -r var; do
  unset "$var"
done < <(compgen -e | grep -E '^(SLURM|SBATCH|SQUEUE|SINFO|SCANCEL)_' || true)

# shellcheck source=tests/slurm/cluster.sh
source "$here/cluster.sh"

# The small region the recipe runs on here, and the docs/caches.md line that gets it instead.
region=-16:15,-16:15
levels=0:1
shards=4
cancelled=2
region_line="REGION=$region LEVELS=$levels SHARDS=$shards"

test_start=$SECONDS
# munged wants its socket's directory and every parent searchable by all.
tmp=$(mktemp -d "${TMPDIR:-/tmp}/pw-slurm.XXXXXX")
chmod 0755 "$tmp"
work=$tmp/work
mkdir -p "$work/build" "$tmp/cluster"
ln -s "$binary" "$work/build/patchwork"

step() { echo "== [$((SECONDS - test_start)) s] $*"; }

show_logs() {
  local f
  for f in "$work"/shards/bake-*.log; do
    [ -e "$f" ] || continue
    echo "----- $f -----"
    cat "$f"
  done
  slurm_logs
}

on_exit() {
  local rc=$1
  if [ "$rc" -ne 0 ]; then
    echo "slurm test: FAILED (exit $rc) after $((SECONDS - test_start)) s; logs follow" >&2
    show_logs >&2 || true
  fi
  slurm_stop || true
  rm -rf "$tmp"
}
trap 'on_exit $?' EXIT
# Interrupted (Ctrl-C, a CTest timeout), still stop the cluster and clean up, through on_exit.
trap 'exit 130' INT
trap 'exit 143' TERM

fail() {
  echo "slurm test: FAIL: $*" >&2
  exit 1
}

# Runs one script of recipe lines in the work dir and prints the id of the job it submitted.
submit() {
  local out
  out=$(cd "$work" && bash -e "$1" 2>&1) || fail "the recipe failed: $out"
  echo "$out" >&2
  [[ "$out" =~ Submitted\ batch\ job\ ([0-9]+) ]] || fail "no job id in sbatch's output: $out"
  echo "${BASH_REMATCH[1]}"
}

expect_state() {
  local state
  state=$(slurm_task_state "$1" "$2") || fail "no state for task $2 of job $1"
  echo "task $2: $state"
  [ "$state" = "$3" ] || fail "task $2 of job $1 is $state, not $3"
}

step "extracting the recipe from $recipe_doc"
[ -r "$recipe_doc" ] || fail "no docs/caches.md at $recipe_doc"
recipe=$(awk '/^<!-- slurm-recipe:end -->/ { inside = 0 }
              inside && !/^```/ { print }
              /^<!-- slurm-recipe:begin -->/ { inside = 1 }' "$recipe_doc")
[ -n "$recipe" ] || fail "no slurm-recipe block in docs/caches.md"
region_re='^(export )?REGION='
[ "$(grep -cE "$region_re" <<<"$recipe")" -eq 1 ] || fail "the recipe has no single REGION= line"
doc_region_line=$(grep -E "$region_re" <<<"$recipe")
# Replacing the values is safe only while the line assigns just these three.
[[ "$doc_region_line" =~ ^(export\ )?REGION=[^[:space:]]+\ LEVELS=[^[:space:]]+\ SHARDS=[^[:space:]]+[[:space:]]*$ ]] ||
  fail "the recipe's REGION line changed shape ('$doc_region_line'); update this test"
region_line=${BASH_REMATCH[1]}$region_line
recipe=${recipe/"$doc_region_line"/"$region_line"}
echo "note: running the recipe of docs/caches.md with '$region_line' in place of" \
  "'$doc_region_line' (the only change)"
printf '%s\n' "$recipe" >"$work/recipe.sh"
# The resubmission of task K is the same sbatch command with --array=K appended: sbatch takes the
# last --array it is given, so put anywhere before the recipe's own it would be overridden.
awk -v extra=" --array=$cancelled" '
  /^sbatch / { in_sbatch = 1 }
  { line = $0 }
  in_sbatch && !/\\$/ { line = line extra; in_sbatch = 0; appended++ }
  { print line }
  END { exit appended == 1 ? 0 : 1 }' "$work/recipe.sh" >"$work/resubmit.sh" ||
  fail "the recipe has no single sbatch command"
sed 's/^/    /' "$work/recipe.sh"

step "starting a one-node Slurm cluster"
slurm_start "$tmp/cluster" || fail "the cluster did not start"

step "running the recipe"
job=$(submit "$work/recipe.sh")
# Cancelled while still pending, an array task vanishes without a record in Slurm 22.05, and one
# that squeue shows running may not have been launched yet; so wait until the bake of the shard
# has committed tiles, then cancel: the task ends CANCELLED with its shard partly baked, and the
# resubmission below has a bake to resume.
shard_db=$work/shards/world-$cancelled.db
deadline=$((SECONDS + 120))
while :; do
  # (Only an existing file: sqlite3 would create an empty one under the bake's feet.)
  tiles=0
  if [ -e "$shard_db" ]; then
    tiles=$(sqlite3 "$shard_db" 'SELECT count(*) FROM tiles' 2>/dev/null) || tiles=0
  fi
  [ "${tiles:-0}" -gt 0 ] && break
  if [ -z "$(squeue -h --jobs="$job" -o %i 2>/dev/null)" ]; then
    fail "task $cancelled ended ($(slurm_task_state "$job" "$cancelled" || true)) before" \
      "it could be cancelled"
  fi
  ((SECONDS < deadline)) || fail "task $cancelled of job $job baked nothing in 120 s"
  sleep 0.1
done
step "cancelling task $cancelled of job $job mid-bake"
scancel "${job}_$cancelled"
slurm_wait "$job" 300 || fail "job $job did not finish"
for ((task = 0; task < shards; task++)); do
  if [ "$task" -eq "$cancelled" ]; then
    expect_state "$job" "$task" CANCELLED
  else
    expect_state "$job" "$task" COMPLETED
  fi
done
cd "$work"
echo "shard $cancelled holds $(sqlite3 "$shard_db" 'SELECT count(*) FROM tiles') tiles after the cancel"

step "merging the incomplete shards (must fail, naming shard $cancelled)"
merge_rc=0
merge_out=$(build/patchwork cache merge --require-complete world.db shards/world-*.db 2>&1) ||
  merge_rc=$?
echo "$merge_out"
echo "(exit $merge_rc)"
[ "$merge_rc" -ne 0 ] || fail "merge --require-complete succeeded with shard $cancelled missing"
# "shard 2", "shard 2/4", "shards 1, 2", "missing shards: 2" ...
grep -Eiq "\bshards?[[:space:]:#]*([0-9]+[,[:space:]]+)*$cancelled([^0-9]|$)" <<<"$merge_out" ||
  fail "the failed merge does not name shard $cancelled"
[ ! -e world.db ] || fail "the failed merge left world.db behind"

step "resubmitting task $cancelled as docs/caches.md says"
sed 's/^/    /' "$work/resubmit.sh"
job2=$(submit "$work/resubmit.sh")
slurm_wait "$job2" 300 || fail "job $job2 did not finish"
expect_state "$job2" "$cancelled" COMPLETED
grep -H . "shards/bake-$cancelled.log" || true

step "merging the complete shards"
build/patchwork cache merge --require-complete world.db shards/world-*.db || fail "merge failed"
step "verifying the merged cache"
build/patchwork cache verify world.db || fail "verify failed"

step "baking the region in one go, for comparison"
build/patchwork bake --region "$region" --levels "$levels" --cache single.db --quiet ||
  fail "the single bake failed"
step "comparing the merged cache with the single bake, row for row"
query='SELECT lod, x, z, hex(data) FROM tiles ORDER BY lod, x, z'
rows=$(sqlite3 world.db 'SELECT count(*) FROM tiles')
single_rows=$(sqlite3 single.db 'SELECT count(*) FROM tiles')
[ "$rows" -gt 0 ] || fail "the merged cache is empty"
[ "$rows" -eq "$single_rows" ] || fail "the merged cache has $rows tiles, the single bake $single_rows"
if ! cmp -s <(sqlite3 world.db "$query") <(sqlite3 single.db "$query"); then
  echo "rows of one cache missing or different in the other (first 20):"
  sqlite3 world.db "ATTACH 'single.db' AS s;
    SELECT 'merged', lod, x, z FROM tiles m WHERE NOT EXISTS (SELECT 1 FROM s.tiles t
      WHERE t.lod = m.lod AND t.x = m.x AND t.z = m.z AND t.data = m.data)
    UNION ALL
    SELECT 'single', lod, x, z FROM s.tiles t WHERE NOT EXISTS (SELECT 1 FROM main.tiles m
      WHERE t.lod = m.lod AND t.x = m.x AND t.z = m.z AND t.data = m.data)
    LIMIT 20"
  fail "the merged cache differs from the single bake"
fi
echo "identical: $rows tiles"

echo "slurm test: passed in $((SECONDS - test_start)) s"
