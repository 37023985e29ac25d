#!/usr/bin/env bash
# The CI recipes of docs/ci/ (GitHub Actions, GitLab CI) and the project's own
# gate: runs the shell steps of both YAML files as their CI systems would
# (the job's variables, bash -e, the checkout as working folder), with BUILD
# pointing at this build and EVAL at a scratch folder. Then:
#   - the committed demo baseline against the fresh demo scores: exit 0, and
#     the JUnit, Markdown summary and JSON verdict where the recipes publish
#     them (GitHub's job summary gets the Markdown);
#   - the GitLab recipe on the same EVAL: make finds everything fresh, exit 0;
#   - one model's prediction degraded on purpose (noise on one sequence):
#     `check` exits 1 and the Markdown names that model first.
# Steps that only install git/curl into the CI container are not run; the
# tools they install must exist here. The recipes' build steps run on this
# build: a no-op after `cmake --build` of the same tree (as in CI), but they
# rebuild what sources edited since then need (and relink everything when
# the tree went from clean to edited, for the recorded commit), so run the
# slow label after building. Usage: SOURCE_DIR BUILD_DIR OUT_DIR
set -euo pipefail
src=$1 build=$2 out=$3
rm -rf "$out"
mkdir -p "$out/home"
fail() { echo "ci_recipe_test: $*" >&2; exit 1; }
# Debian's Python (python3-yaml, python3-numpy from scripts/install-deps.sh).
PY=/usr/bin/python3
for tool in git curl; do command -v "$tool" >/dev/null || fail "$tool: missing (the recipes install it)"; done

# Runs the steps listed in $1 (files) in $src; prints each step's exit code.
run_steps() {
  local list=$1 log=$2 rc step
  : > "$log"
  while IFS= read -r step; do
    case "$step" in *.prepare.sh) continue ;; esac
    rc=0
    (cd "$src" && source "$(dirname "$step")/env.sh" && bash -eo pipefail "$step") >> "$log" 2>&1 || rc=$?
    echo "$(basename "$step") $rc"
  done < "$list"
}

export HOME=$out/home  # `git config --global` of the recipes stays here
export BUILD=$build EVAL=$out/eval GITHUB_STEP_SUMMARY=$out/github_step_summary.md
: > "$GITHUB_STEP_SUMMARY"
unset AE_GITLAB_TOKEN CI_MERGE_REQUEST_IID

for kind in github gitlab; do
  yml=$src/docs/ci/$([ $kind = github ] && echo github-actions.yml || echo gitlab-ci.yml)
  mkdir -p "$out/$kind"
  "$PY" "$src/tests/pipeline/ci_recipe_steps.py" $kind "$yml" "$out/$kind" > "$out/$kind/steps.txt" ||
    fail "$yml: cannot read its steps"
  n=$(grep -vc prepare "$out/$kind/steps.txt")
  [ "$n" -ge 4 ] || fail "$yml: only $n shell steps"
  grep -q "eval/check/junit.xml" "$yml" || fail "$yml: does not publish eval/check/junit.xml"
  # The published paths are EVAL's default (eval/) + check/.
  grep -q '^ *EVAL: eval$' "$yml" || fail "$yml: EVAL is not eval, the published paths' folder"
  start=$(date +%s)
  run_steps "$out/$kind/steps.txt" "$out/$kind/log.txt" > "$out/$kind/codes.txt"
  if grep -qv ' 0$' "$out/$kind/codes.txt"; then
    tail -30 "$out/$kind/log.txt" >&2
    fail "$kind recipe: a step failed: $(grep -v ' 0$' "$out/$kind/codes.txt" | tr '\n' ' ')"
  fi
  for f in junit.xml summary.md verdict.json; do
    [ -s "$EVAL/check/$f" ] || fail "$kind recipe: $EVAL/check/$f not written"
  done
  grep -q '"verdict": "pass"' "$EVAL/check/verdict.json" || fail "$kind: verdict is not pass"
  head -1 "$EVAL/check/summary.md" | grep -q "check: PASS" || fail "$kind: summary is not PASS"
  echo "$kind recipe: $(wc -l < "$out/$kind/codes.txt") steps passed in $(( $(date +%s) - start )) s"
done
grep -q "avatar-eval check: PASS" "$GITHUB_STEP_SUMMARY" || fail "the GitHub job summary lacks the check"
cp "$EVAL/check/summary.md" "$out/summary-pass.md"

# A prediction degraded on purpose: delay_40ms's kenji_conversation with
# noise on every coefficient (fixed seed), in a copy of the demo manifest.
demo=$build/assets/demo
"$PY" - "$demo" "$out/degraded" << 'PY'
import json, os, sys
import numpy as np
demo, out = sys.argv[1:3]
os.makedirs(out + "/delay_40ms", exist_ok=True)
m = json.load(open(demo + "/manifest.json"))
for s in m["sequences"]:
    for k in ("gt", "audio"):
        if k in s:
            s[k] = os.path.join(demo, s[k])
for model in m["models"]:
    model["predictions"] = os.path.join(demo, model["predictions"])
    if model["name"] == "delay_40ms":
        src = model["predictions"]
        for f in os.listdir(src):
            a = np.load(os.path.join(src, f))
            if f.startswith("kenji_conversation"):
                rng = np.random.default_rng(17)
                a = np.clip(a + rng.normal(0, 0.2, a.shape).astype(a.dtype), 0, 1)
            np.save(os.path.join(out, "delay_40ms", f), a)
        model["predictions"] = out + "/delay_40ms"
json.dump(m, open(out + "/manifest.json", "w"), indent=1)
PY
export MANIFEST=$out/degraded/manifest.json
# GitHub's score and check steps.
grep -l -e "Makefile.eval" -e 'avatar-eval" check' $(grep -v prepare "$out/github/steps.txt") \
  > "$out/github/make-steps.txt"
run_steps "$out/github/make-steps.txt" "$out/degraded/log.txt" > "$out/degraded/codes.txt"
codes=$(awk '{print $2}' "$out/degraded/codes.txt" | tr '\n' ' ')
[ "$codes" = "0 1 " ] || { tail -30 "$out/degraded/log.txt" >&2; fail "degraded: step exit codes $codes, expected 0 1"; }
grep -q '"verdict": "regressed"' "$EVAL/check/verdict.json" || fail "degraded: verdict is not regressed"
md=$EVAL/check/summary.md
head -1 "$md" | grep -q "check: REGRESSED" || fail "degraded: $md does not say REGRESSED"
# The first data row of the regressions table (after its header and rule).
first=$(awk '/^### Regressions, worst first/ { f = 1; next }
  f && /^\|/ { if (++n == 3) { print; exit } }' "$md")
[ -n "$first" ] || fail "degraded: no regression table in $md"
case "$first" in "| delay_40ms | "*) ;; *) fail "degraded: the first regression is not delay_40ms: $first" ;; esac
echo "degraded prediction: exit 1, first in the summary: $first"
