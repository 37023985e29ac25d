# GitLab CI: score the demo window and gate on the committed baselines.
# Copy to .gitlab-ci.yml (or include it). For your own models, point MANIFEST
# at your manifest and BASELINE at your committed baseline folder (made once
# with `make -f Makefile.eval ... BASELINE=dir baseline`). To post the
# Markdown summary on merge requests, set a masked CI/CD variable
# AE_GITLAB_TOKEN (a project access token with the api scope).
# tests/pipeline/ci_recipe_test.sh runs the `script:` lines of this file.
render-metrics:
  image: debian:12
  timeout: 1h
  variables:
    BUILD: build
    EVAL: eval
    MANIFEST: build/assets/demo/manifest.json
    FRAMES: "600:650"
    BASELINE: tests/data/baseline
    TOLERANCES: tests/data/baseline/tolerances.json
  before_script:
    - apt-get update -q && apt-get install -y -q --no-install-recommends git ca-certificates curl
  script:
    - git config --global --add safe.directory "$PWD"
    - scripts/install-deps.sh
    - cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release
    - cmake --build "$BUILD" -j2
    - make -f Makefile.eval BUILD="$BUILD" MANIFEST="$MANIFEST" EVAL="$EVAL" DETECTOR=image FRAMES="$FRAMES" -j2 tables
    - mkdir -p "$EVAL/check"
    # Exit 1: a regression; 2: not the same evaluation (or bad input).
    - '"$BUILD/pipeline/avatar-eval" check --baseline "$BASELINE" --results "$EVAL/models" --tolerances "$TOLERANCES" --junit "$EVAL/check/junit.xml" --markdown "$EVAL/check/summary.md" --json "$EVAL/check/verdict.json"'
  after_script:
    - |
      if [ -n "${AE_GITLAB_TOKEN:-}" ] && [ -n "${CI_MERGE_REQUEST_IID:-}" ] && [ -f "$EVAL/check/summary.md" ]; then
        curl -sS --fail --request POST --header "PRIVATE-TOKEN: $AE_GITLAB_TOKEN" \
          --data-urlencode "body@$EVAL/check/summary.md" \
          "$CI_API_V4_URL/projects/$CI_PROJECT_ID/merge_requests/$CI_MERGE_REQUEST_IID/notes"
      fi
  artifacts:
    when: always
    paths:
      - eval/check/
      - eval/comparison.md
    reports:
      junit: eval/check/junit.xml
