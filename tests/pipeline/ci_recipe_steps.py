"""Prints the shell steps of a CI recipe (docs/ci/*.yml), for ci_recipe_test.sh.

Usage: ci_recipe_steps.py github|gitlab FILE OUT_DIR
Writes OUT_DIR/env.sh (the recipe's variables as exports) and one
OUT_DIR/step-NN.sh per shell step, in the order the CI system runs them:
GitHub Actions `run:` steps; GitLab `before_script`, `script` (one step per
line, as GitLab stops at the first failing line) and `after_script`. Steps
that only prepare the CI container (apt-get installing git, curl) are written
as step-NN.prepare.sh: the test checks their tools exist instead of running
apt. Prints the step files, one per line.
"""
import os
import shlex
import sys

import yaml


def main():
    kind, path, out = sys.argv[1:4]
    with open(path) as f:
        doc = yaml.safe_load(f)
    steps = []
    if kind == "github":
        (job,) = doc["jobs"].values()
        env = job.get("env", {})
        for s in job["steps"]:
            if "run" in s:
                steps.append(s["run"])
    elif kind == "gitlab":
        (job,) = [v for k, v in doc.items() if isinstance(v, dict) and "script" in v]
        env = job.get("variables", {})
        for key in ("before_script", "script", "after_script"):
            steps.extend(job.get(key, []))
    else:
        sys.exit("ci_recipe_steps.py: kind must be github or gitlab, not " + kind)
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "env.sh"), "w") as f:
        for k, v in env.items():
            f.write("export %s=${%s-%s}\n" % (k, k, shlex.quote(str(v))))
    for i, s in enumerate(steps):
        prepare = s.lstrip().startswith("apt-get")
        name = os.path.join(out, "step-%02d%s.sh" % (i, ".prepare" if prepare else ""))
        with open(name, "w") as f:
            f.write(s if s.endswith("\n") else s + "\n")
        print(name)


if __name__ == "__main__":
    main()
