#!/usr/bin/env bash
# Checks that the Slurm recipes of docs/caches.md (a sharded bake) and docs/static-export.md (a
# sharded static export) work as written, on a throwaway one-node cluster, each on a smaller
# region: it cancels one task midway, sees the merge (or export --verify) refuse the incomplete
# set of shards, resubmits the task as the document says, and compares the result with one
# single-process run, row for row (the caches) and file for file (the exports).
#
#   tests/slurm/test_slurm_recipes.sh PATCHWORK_BINARY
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
export_doc=$here/../../docs/static-export.md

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
# shellcheck source=tests/slurm/recipe.sh
source "$here/recipe.sh"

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
  for f in "$work"/shards/bake-*.log "$work"/logs/export-*.log; do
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

step "extracting the recipe from $recipe_doc"
recipe_extract "$recipe_doc" slurm-recipe "$region_line" "$work" "$cancelled"

step "starting a one-node Slurm cluster"
slurm_start "$tmp/cluster" || fail "the cluster did not start"

step "running the recipe"
job=$(recipe_submit "$work/recipe.sh")
# Cancelled while still pending, an array task vanishes without a record in Slurm 22.05, and one
# that squeue shows running may not have been launched yet; so wait until the bake of the shard
# has committed tiles, then cancel: the task ends CANCELLED with its shard partly baked, and the
# resubmission below has a bake to resume.
shard_db=$work/shards/world-$cancelled.db
# (Only an existing file: sqlite3 would create an empty one under the bake's feet.)
bake_committed() {
  local tiles=0
  [ -e "$shard_db" ] && { tiles=$(sqlite3 "$shard_db" 'SELECT count(*) FROM tiles' 2>/dev/null) || tiles=0; }
  [ "${tiles:-0}" -gt 0 ]
}
step "cancelling task $cancelled of job $job mid-bake, once it has committed tiles"
recipe_cancel_midway "$job" "$cancelled" "$shards" bake_committed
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
job2=$(recipe_submit "$work/resubmit.sh")
slurm_wait "$job2" 300 || fail "job $job2 did not finish"
recipe_expect_state "$job2" "$cancelled" COMPLETED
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


step "extracting the export recipe from $export_doc"
recipe_extract "$export_doc" slurm-export-recipe "$region_line" "$work" "$cancelled"
step "running the export recipe"
job3=$(recipe_submit "$work/recipe.sh")
# As above: cancelled once its shard has written tiles (listed in its manifest).
manifest=$work/site/manifests/shard-$cancelled-of-$shards.txt
export_listed() { [ -e "$manifest" ] && grep -q '\.glb$' "$manifest"; }
step "cancelling task $cancelled of job $job3 mid-export, once it has listed tiles"
recipe_cancel_midway "$job3" "$cancelled" "$shards" export_listed
step "verifying the incomplete export (must fail, naming shard $cancelled)"
verify_rc=0
verify_out=$(build/patchwork export --verify site 2>&1) || verify_rc=$?
echo "$verify_out" | head -12
[ "$verify_rc" -eq 1 ] || fail "export --verify exited $verify_rc on an export with shard $cancelled cancelled"
grep -q "shard $cancelled/$shards: .*not complete" <<<"$verify_out" || fail "export --verify does not name shard $cancelled as not complete"
grep -Eq "(missing|not in any manifest).*\(shard $cancelled/$shards\)" <<<"$verify_out" ||
  fail "export --verify does not name shard $cancelled's missing files"

step "resubmitting export task $cancelled as docs/static-export.md says"
sed 's/^/    /' "$work/resubmit.sh"
job4=$(recipe_submit "$work/resubmit.sh")
slurm_wait "$job4" 300 || fail "job $job4 did not finish"
recipe_expect_state "$job4" "$cancelled" COMPLETED
grep -H . "logs/export-$cancelled.log" | tail -3 || true
step "verifying the export"
build/patchwork export --verify site || fail "export --verify failed after the resubmission"
step "exporting the region in one process, for comparison"
build/patchwork export --format 3dtiles --region "$region" --levels "$levels" --out single --quiet | head -1 ||
  fail "the single export failed"
step "comparing the sharded export with the single one, file for file"
diff -r -x manifests site single || fail "the sharded export differs from the single one"
echo "identical: $(find single -type f -not -path 'single/manifests/*' | wc -l) files"

echo "slurm test: passed in $((SECONDS - test_start)) s"
