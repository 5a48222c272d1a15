#!/usr/bin/env bash
# The README's first command: install what is missing, build, run the default planning run.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
if ./build/apps/kpmp/kpmp --help | grep -q '^  plan'; then
  ./build/apps/kpmp/kpmp plan configs/runs/scenario1.yaml --out build/scenario1_plan.json
else
  ./build/apps/kpmp/kpmp check configs/runs/scenario1.yaml
fi
