# Sourced by batch_test.sh and slurm_test.sh (which define fail).

# The reduced demo manifest (2 sequences x 3 models) pointing at the demo's
# files by absolute path. Usage: write_reduced_manifest DEMO_DIR OUT_JSON
write_reduced_manifest() {
  cat > "$2" << EOF2
{"schema": "avatar-eval/manifest", "version": 1,
 "sequences": [
  {"id": "amara_descriptive", "avatar": "amara", "subject": "amara", "task": "descriptive",
   "gt": "$1/gt/amara_descriptive.npy", "fps": 100},
  {"id": "kenji_conversation", "avatar": "kenji", "subject": "kenji", "task": "conversation",
   "gt": "$1/gt/kenji_conversation.npy", "fps": 100}],
 "models": [
  {"name": "copy", "predictions": "$1/predictions/copy"},
  {"name": "delay_80ms", "predictions": "$1/predictions/delay_80ms"},
  {"name": "smooth_s4", "predictions": "$1/predictions/smooth_s4"}]}
EOF2
}

# Every output of batch folder $1 (models, shards, comparison.*; hidden files
# aside) has the same bytes in folder $2, and $2 has no other; prints how many
# files were compared. Usage: n=$(compare_outputs A B) || exit 1
compare_outputs() {
  local n=0 f
  while IFS= read -r f; do
    [ -f "$2/$f" ] || fail "$2/$f: missing ($1 has it)"
    cmp -s "$1/$f" "$2/$f" || fail "$2/$f differs from $1/$f"
    n=$((n + 1))
  done < <(cd "$1" && find models shards comparison.md comparison.csv comparison.tex -type f \
    -not -path '*/.*' | LC_ALL=C sort)
  while IFS= read -r f; do
    [ -f "$1/$f" ] || fail "$2/$f: not in $1"
  done < <(cd "$2" && find models shards comparison.md comparison.csv comparison.tex -type f \
    -not -path '*/.*' | LC_ALL=C sort)
  echo "$n"
}
