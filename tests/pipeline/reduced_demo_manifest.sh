# Sourced by batch_test.sh and slurm_test.sh: the reduced demo manifest
# (2 sequences x 3 models) pointing at the demo's files by absolute path.
# Usage: write_reduced_manifest DEMO_DIR OUT_JSON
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
