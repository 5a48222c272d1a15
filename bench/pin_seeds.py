#!/usr/bin/env python3
"""Seeds for the real-engine planning tests, picked from a planner table.

tests/planner/engine_planning_test.cpp pins one seed and iteration budget per scene case. Any
change that alters plans (a new default, a physics change) invalidates them, and the table it
is measured on already holds what a new pin needs: with an iteration budget a seed's plan does
not depend on time or thread count, and the bench executes each plan from the stream the test
uses (seed + kBenchExecutionSeedOffset). Per case this prints the seeds whose plan does the task
in most (>= 11) of its 20 own-engine executions, fewest iterations first, and a SceneCase line
for the first (budget: the iterations plus about 10 %, rounded up to 10).

    python3 bench/pin_seeds.py bench/results/planner_table_ordered_ode/results.csv \\
        bench/results/planner_table_ordered_bullet/results.csv

`--case SCENE ENGINE R` (repeatable) replaces the test's own list of cases.
"""
import argparse
import csv
import math

# The cases "KRRT plans every shipped scene in both engines" pins.
TEST_CASES = [
    ('scenario1', 'ode', 0.6), ('scenario1', 'bullet', 0.6),
    ('real_robot', 'ode', 0.6), ('real_robot', 'bullet', 0.6),
    ('scenario3', 'ode', 0.6), ('scenario3', 'bullet', 0.6),
    ('scenario3', 'ode', 0.9), ('scenario3', 'bullet', 0.9),
    ('scenario2', 'ode', 0.6), ('scenario2', 'ode', 0.9), ('scenario2', 'bullet', 0.6),
]
MOST = 11  # of 20 executions


def budget(iterations):
    return int(math.ceil(iterations * 1.1 / 10.0)) * 10


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('csv', nargs='+', help='kpmp bench results.csv files')
    parser.add_argument('--case', nargs=3, action='append', metavar=('SCENE', 'ENGINE', 'R'))
    parser.add_argument('--show', type=int, default=4, help='candidates listed per case')
    args = parser.parse_args()
    rows = []
    for path in args.csv:
        with open(path, newline='') as f:
            rows += list(csv.DictReader(f))
    cases = [(s, e, float(r)) for s, e, r in args.case] if args.case else TEST_CASES
    for scene, engine, r_threshold in cases:
        runs = [row for row in rows if row['scene'] == scene and row['engine'] == engine and
                abs(float(row['robustness_threshold']) - r_threshold) < 1e-9]
        solved = [row for row in runs if row['solved'] == '1']
        good = []
        for row in solved:
            task = row.get('exec_%s_task_successes' % engine)
            if not task:
                raise SystemExit('%s %s: no task-judged execution columns in this CSV' % (scene, engine))
            good.append((int(row['iterations']), int(row['seed']), int(task),
                         int(row['exec_%s_successes' % engine])))
        good = sorted(g for g in good if g[2] >= MOST)
        print('%s %s R = %g: %d runs, %d solved, %d doing the task in >= %d/20' %
              (scene, engine, r_threshold, len(runs), len(solved), len(good), MOST))
        for iterations, seed, task, rules in good[:args.show]:
            print('  seed %d: %d iterations, task %d/20, every rule %d/20' % (seed, iterations, task, rules))
        if good:
            iterations, seed, task, rules = good[0]
            print('  {"%s.yaml", "%s", %g, %d, %d, %d, %d},  // %d iterations, %d/20 (task %d/20)' %
                  (scene, engine, r_threshold, seed, budget(iterations), rules, task, iterations, rules, task))


if __name__ == '__main__':
    main()
