# GitHub Actions: score the demo window and gate on the committed baselines.
# Copy to .github/workflows/avatar-eval.yml. For your own models, point
# MANIFEST at your manifest and BASELINE at your committed baseline folder
# (made once with `make -f Makefile.eval ... BASELINE=dir baseline`).
# tests/pipeline/ci_recipe_test.sh runs the `run:` steps of this file.
name: avatar-eval
on: [push, pull_request]
jobs:
  render-metrics:
    runs-on: ubuntu-latest
    container: debian:12          # the platform avatar-eval is built for
    timeout-minutes: 60
    env:
      BUILD: build
      EVAL: eval
      MANIFEST: build/assets/demo/manifest.json
      FRAMES: "600:650"
      BASELINE: tests/data/baseline
      TOLERANCES: tests/data/baseline/tolerances.json
    steps:
      - name: git for the checkout (the build records the commit)
        run: apt-get update -q && apt-get install -y -q --no-install-recommends git ca-certificates
      - uses: actions/checkout@v4
      - name: build
        run: |
          git config --global --add safe.directory "$PWD"
          scripts/install-deps.sh
          cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release
          cmake --build "$BUILD" -j2
      - name: score
        run: |
          make -f Makefile.eval BUILD="$BUILD" MANIFEST="$MANIFEST" EVAL="$EVAL" \
            DETECTOR=image FRAMES="$FRAMES" -j2 tables
      - name: check against the baselines
        # Exit 1: a regression; 2: not the same evaluation (or bad input).
        run: |
          mkdir -p "$EVAL/check"
          "$BUILD/pipeline/avatar-eval" check --baseline "$BASELINE" --results "$EVAL/models" \
            --tolerances "$TOLERANCES" --junit "$EVAL/check/junit.xml" \
            --markdown "$EVAL/check/summary.md" --json "$EVAL/check/verdict.json"
      - name: job summary
        if: always()
        run: |
          if [ -f "$EVAL/check/summary.md" ] && [ -n "${GITHUB_STEP_SUMMARY:-}" ]; then
            cat "$EVAL/check/summary.md" >> "$GITHUB_STEP_SUMMARY"
          fi
      - name: JUnit report
        if: always()
        uses: mikepenz/action-junit-report@v4
        with:
          report_paths: eval/check/junit.xml
      - name: keep the reports
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: avatar-eval-check
          path: |
            eval/check/
            eval/comparison.md
