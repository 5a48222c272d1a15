#!/bin/sh
# usage: cli_knowledge_fails.sh KPMP RUN_YAML TEXT [KPMP_ARGS...]
# `kpmp knowledge RUN_YAML KPMP_ARGS...` must end with exit code 2 and print TEXT (a fixed string).
set -u
kpmp=$1 run=$2 text=$3
shift 3
out=$("$kpmp" knowledge "$run" "$@" 2>&1)
rc=$?
echo "$out"
[ $rc -eq 2 ] || { echo "exit $rc, expected 2"; exit 1; }
echo "$out" | grep -qF -- "$text" || { echo "the output lacks: $text"; exit 1; }
