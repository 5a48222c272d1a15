#!/usr/bin/env python3
"""Side-by-side comparison of two planner tables (kpmp bench results CSVs) at one R_threshold,
over the seeds both cover: planning success, execution success of the solved plans in their own
engine and in the other one, and task success (solved fraction x own-engine execution success).

  python3 bench/compare_tables.py bench/results/planner_table/results.csv \
      bench/results/planner_table_path/results.csv --labels "Alg. 2" path --seeds 1-5
"""
import argparse
import csv


def load(path, r_threshold, seeds, judge):
    column = 'exec_%s_task_successes' if judge == 'task' else 'exec_%s_successes'
    out = {}
    for row in csv.DictReader(open(path, newline='')):
        if row.get('robustness_threshold') != r_threshold or int(row['seed']) not in seeds:
            continue
        d = out.setdefault((row['run'], row['engine']),
                           dict(n=0, solved=0, own=0, own_n=0, other=0, other_n=0))
        d['n'] += 1
        if row['solved'] != '1':
            continue
        d['solved'] += 1
        own = row['engine']
        other = 'bullet' if own == 'ode' else 'ode'
        for key, engine in (('own', own), ('other', other)):
            if judge == 'task' and row.get('exec_%s_trials' % engine) and (column % engine) not in row:
                raise SystemExit('%s: no task-judged execution columns (recorded before them); use --judge rules' % path)
            d[key] += int(row.get(column % engine) or 0)
            d[key + '_n'] += int(row.get('exec_%s_trials' % engine) or 0)
    return out


def pct(s, t):
    return '%d/%d = %.0f %%' % (s, t, 100.0 * s / t) if t else '-'


def task(d):
    if not d or not d['n']:
        return 0.0
    return 100.0 * d['solved'] / d['n'] * (d['own'] / d['own_n'] if d['own_n'] else 0.0)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('a')
    ap.add_argument('b')
    ap.add_argument('--labels', nargs=2, default=['A', 'B'])
    ap.add_argument('--r', default='0.6', help='robustness_threshold as written in the CSVs')
    ap.add_argument('--seeds', default='1-10', help='inclusive range, e.g. 1-5')
    ap.add_argument('--judge', choices=['rules', 'task'], default='rules',
                    help='execution verdicts: every planning rule (every table has them) or the task')
    args = ap.parse_args()
    lo, hi = (int(x) for x in args.seeds.split('-'))
    seeds = range(lo, hi + 1)
    a, b = load(args.a, args.r, seeds, args.judge), load(args.b, args.r, seeds, args.judge)
    la, lb = args.labels
    print('| scene | engine | solved (%s) | solved (%s) | exec own engine (%s) | exec own engine (%s) '
          '| exec other engine (%s) | exec other engine (%s) | task success (%s / %s) |'
          % (la, lb, la, lb, la, lb, la, lb))
    print('|---|---|---|---|---|---|---|---|---|')
    empty = dict(n=0, solved=0, own=0, own_n=0, other=0, other_n=0)
    for key in sorted(set(a) | set(b)):
        x, y = a.get(key, empty), b.get(key, empty)
        print('| %s | %s | %d/%d | %d/%d | %s | %s | %s | %s | %.0f %% / %.0f %% |' % (
            key[0], key[1], x['solved'], x['n'], y['solved'], y['n'], pct(x['own'], x['own_n']),
            pct(y['own'], y['own_n']), pct(x['other'], x['other_n']), pct(y['other'], y['other_n']),
            task(x), task(y)))


if __name__ == '__main__':
    main()
