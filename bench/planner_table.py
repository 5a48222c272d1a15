#!/usr/bin/env python3
"""The planner issue's table from a planner_table.yaml sweep CSV: per scene x engine x R_threshold,
planning success within the time limit, median planning time (solved runs and all runs, unsolved
counted at the limit), and execution success over the solved plans' trials in each engine:
judged by the task's failures (kpmp execute's default) with, in brackets, the share that also kept
every planning rule; sweeps recorded before the task columns show the rules' judgement alone.

    python3 bench/planner_table.py bench/results/planner_table/results.csv > table.md

Given several CSVs, a run of a later one replaces the run with the same id in an earlier one
(a sweep that re-records some cells: planner_table_task.csv planner_table_bullet.csv).
"""
import csv
import statistics
import sys
from collections import defaultdict


def main(paths):
    by_id = {}
    for path in paths:
        for r in csv.DictReader(open(path)):
            if r["id"] != "id":
                by_id[r["id"]] = r
    rows = list(by_id.values())
    groups = defaultdict(list)
    for r in rows:
        groups[(r["scene"], r["engine"], float(r["robustness_threshold"]))].append(r)
    # Execution columns: every engine some plan was executed in (a sweep of one planning engine
    # may execute its plans in both).
    engines = sorted({k[len("exec_"):-len("_trials")] for r in rows for k, v in r.items()
                      if k.startswith("exec_") and k.endswith("_trials") and v not in ("", "0")}
                     | {r["engine"] for r in rows})
    print("| scene | engine | R | solved | median time, solved (s) | median time, all (s) | "
          + " | ".join(f"exec in {e}" for e in engines) + " |")
    print("|---|---|---|---|---|---|" + "---|" * len(engines))
    for (scene, engine, r_thr), g in sorted(groups.items()):
        errors = [r for r in g if r["status"] == "error"]
        ok = [r for r in g if r["status"] != "error"]
        solved = [r for r in ok if r["solved"] == "1"]
        limit = float(g[0]["time_limit"])
        t_solved = [float(r["planning_time"]) for r in solved]
        t_all = [float(r["planning_time"]) if r["solved"] == "1" else limit for r in ok]
        cells = []
        for e in engines:
            trials = sum(int(r[f"exec_{e}_trials"] or 0) for r in solved)
            succ = sum(int(r[f"exec_{e}_successes"] or 0) for r in solved)
            task_col = f"exec_{e}_task_successes"
            if not trials:
                cells.append("-")
            elif task_col in g[0]:
                task = sum(int(r[task_col] or 0) for r in solved)
                cells.append(f"{task}/{trials} = {100.0 * task / trials:.0f} % (rules {100.0 * succ / trials:.0f} %)")
            else:
                cells.append(f"rules {succ}/{trials} = {100.0 * succ / trials:.0f} %")
        med_s = f"{statistics.median(t_solved):.1f}" if t_solved else "-"
        med_a = f"{statistics.median(t_all):.1f}" if t_all else "-"
        note = f" ({len(errors)} errors)" if errors else ""
        print(f"| {scene} | {engine} | {r_thr:g} | {len(solved)}/{len(ok)}{note} | {med_s} | {med_a} | "
              + " | ".join(cells) + " |")


if __name__ == "__main__":
    main(sys.argv[1:])
