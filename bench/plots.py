#!/usr/bin/python3
"""Plots and summary tables of a kpmp benchmark sweep (kpmp bench).

Reads one or more results CSVs (shards may be passed separately or concatenated; repeated header
lines and duplicate run ids are dropped) and writes into --out:

  fig6a_planning_success_vs_bias.png  paper Fig. 6a: KRRT planning success vs bias B, one line per
                                      scene, one panel per plan engine
  fig6b_execution_success_vs_R.png    paper Fig. 6b: execution success of the computed plans vs
                                      robustness threshold R, one line per scene, per engine
  engine_comparison.png               ODE vs Bullet per scene: planning success, median planning
                                      time, execution success (own engine)
  transfer_matrix.png                 per scene, success of plans made in engine P (rows) and
                                      executed in engine E (columns)
  baselines.png                       planning and execution success per planner and scene
  summary.md                          the tables behind every plot

Every rate carries a 95% Wilson score interval. Uses only the standard library and matplotlib
(Debian: python3-matplotlib). Runs with status error/crash (a bad input or a dying process, not a
planning outcome) are left out of every rate and listed separately in summary.md.
"""

import argparse
import csv
import math
import os
import statistics
import sys
import tempfile
import warnings
from collections import OrderedDict, defaultdict

Z = 1.959963984540054  # 95% two-sided normal quantile


def wilson(k, n):
    """95% Wilson score interval for k successes in n trials; (0, 1) when n == 0."""
    if n == 0:
        return 0.0, 1.0
    p = k / n
    denom = 1 + Z * Z / n
    centre = (p + Z * Z / (2 * n)) / denom
    half = Z * math.sqrt(p * (1 - p) / n + Z * Z / (4 * n * n)) / denom
    return max(0.0, centre - half), min(1.0, centre + half)


def is_task_column(col):
    return col.startswith("exec_") and (col.endswith("_task_successes") or col.endswith("_task_failures"))


def without_task(header):
    return [c for c in header if not is_task_column(c)]


def read_rows(paths, keep=None):
    """Rows of the CSVs, one per id. keep: a set of (path, line) to report, None for all rows."""
    rows, seen, header = [], set(), None
    for path in paths:
        with open(path, newline="", encoding="utf-8-sig") as f:
            text = f.read()
        if text and not text.endswith("\n"):
            text = text[: text.rfind("\n") + 1]  # a torn last row is not a finished run
        file_header = None
        # Lines are counted as kpmp counts them (split at '\n' only) so that keep's lines match.
        for line_no, line in enumerate(text.split("\n"), start=1):
            fields = next(csv.reader([line.rstrip("\r")]), [])
            if not fields:
                continue
            # Each file starts with a header; files concatenated by hand repeat it, with or without
            # the task columns (shards resumed across the change), and the rows after it follow it.
            if file_header is None or (fields != file_header and fields[0] == "id"):
                file_header = fields
                if header is None:
                    header = fields
                elif without_task(fields) != without_task(header):
                    sys.exit("%s: header differs from %s" % (path, paths[0]))
                continue
            if fields == file_header:
                continue
            if keep is not None and (path, line_no) not in keep:
                continue
            row = dict(zip(file_header, fields))
            if row["id"] in seen:
                continue
            seen.add(row["id"])
            rows.append(row)
    rows.sort(key=lambda r: (int(r["index"]), r["id"]))
    # Rows judged both ways next to rows judged by every rule alone cannot share a table: all are
    # then reported by every rule (as kpmp bench --report-only does for the OMPL logs).
    engines = exec_engines(header or [])
    executed = [(r, e) for r in rows for e in engines if r.get("exec_%s_trials" % e, "") not in ("", "0")]
    if any(task_judged(r, e) for r, e in executed) and not all(task_judged(r, e) for r, e in executed):
        print("plots.py: some runs were executed before the task judge was recorded; every execution is "
              "reported as judged by every planning rule", file=sys.stderr)
        for r in rows:
            for c in [c for c in r if is_task_column(c)]:
                del r[c]
        header = without_task(header)
    return header or [], rows


def exec_engines(header):
    return sorted(c[5:-7] for c in header if c.startswith("exec_") and c.endswith("_trials"))


def num(row, key):
    v = row.get(key, "")
    return float(v) if v not in ("", None) else None


def scene_of(r):
    return r["scene"] or r["run"]


def cell(text):
    """Text for a Markdown table cell: a '|' in a scene or run name would split the cell."""
    return str(text).replace("\\", "\\\\").replace("|", "\\|").replace("<", "&lt;")


def varied(r):
    """{name: value} of the parameters this run's experiment varies (from its id)."""
    parts = r["id"].split("/")
    if len(parts) != 6:
        return {}
    out = {}
    for item in parts[4].split(","):
        name, _, value = item.partition("=")
        out[name] = float(value)
    return out


def task_judged(r, engine):
    # Sweeps recorded before the task columns judged executions by every planning rule alone.
    return ("exec_%s_task_successes" % engine) in r


def exec_tally(r, engine):
    # The task's verdict (kpmp execute's default) where recorded, else every rule's.
    t = r.get("exec_%s_trials" % engine, "")
    s = r.get(("exec_%s_task_successes" if task_judged(r, engine) else "exec_%s_successes") % engine, "")
    if t in ("", None):
        return 0, 0
    return int(s or 0), int(t)


def fmt_rate(k, n):
    if n == 0:
        return "n/a"
    lo, hi = wilson(k, n)
    return "%.0f%% [%.0f, %.0f] (%d/%d)" % (100 * k / n, 100 * lo, 100 * hi, k, n)


def publish(tmp, path):
    """Renames tmp to path with the mode a new file gets (mkstemp makes it 0600)."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    os.replace(tmp, path)


def save(fig, path):
    # Atomic: a reader never sees a half-written PNG.
    d = os.path.dirname(path) or "."
    fd, tmp = tempfile.mkstemp(prefix="." + os.path.basename(path), suffix=".png", dir=d)
    os.close(fd)
    fig.savefig(tmp, dpi=120, bbox_inches="tight")
    publish(tmp, path)


def yerr(k, n):
    """(below, above) error-bar lengths of the Wilson interval around k/n; never negative (the
    interval's ends can miss 0 or 1 by a rounding error)."""
    if n == 0:
        return 0.0, 0.0
    lo, hi = wilson(k, n)
    return max(0.0, k / n - lo), max(0.0, hi - k / n)


def errorbar_line(ax, xs, ks, ns, label, marker="o"):
    ys = [k / n if n else float("nan") for k, n in zip(ks, ns)]
    lo = [yerr(k, n)[0] for k, n in zip(ks, ns)]
    hi = [yerr(k, n)[1] for k, n in zip(ks, ns)]
    ax.errorbar(xs, ys, yerr=[lo, hi], marker=marker, capsize=3, label=label)


def by_engine(rows):
    out = OrderedDict()
    for r in rows:
        out.setdefault(r["engine"], []).append(r)
    return out


def sweep_curve(rows, param, success):
    """scene -> sorted [(x, k, n)] for runs varying `param`; success(r) -> (k, n)."""
    acc = defaultdict(lambda: defaultdict(lambda: [0, 0]))
    for r in rows:
        v = varied(r)
        if param not in v:
            continue
        k, n = success(r)
        cell = acc[scene_of(r)][v[param]]
        cell[0] += k
        cell[1] += n
    return {s: sorted((x, kn[0], kn[1]) for x, kn in d.items()) for s, d in sorted(acc.items())}


def planning_success(r):
    return (1 if r["solved"] == "1" else 0), 1


def own_engine_execution(r):
    # Execution success of computed plans, executed in the engine they were planned in.
    return exec_tally(r, r["engine"]) if r["solved"] == "1" else (0, 0)


def figure_sweep(plt, rows, param, success, xlabel, ylabel, title, path, md, md_title):
    krrt = [r for r in rows if r["planner"] == "krrt"]
    engines = by_engine([r for r in krrt if param in varied(r)])
    if not engines:
        return False
    fig, axes = plt.subplots(1, len(engines), figsize=(5.5 * len(engines), 4), squeeze=False)
    md.append("## %s\n" % md_title)
    for ax, (engine, erows) in zip(axes[0], engines.items()):
        curves = sweep_curve(erows, param, success)
        md.append("Engine **%s**\n" % engine)
        xs_all = sorted({x for c in curves.values() for x, _, _ in c})
        md.append("| scene | " + " | ".join("%s=%g" % (param, x) for x in xs_all) + " |")
        md.append("|---|" + "---|" * len(xs_all))
        for scene, c in curves.items():
            errorbar_line(ax, [x for x, _, _ in c], [k for _, k, _ in c], [n for _, _, n in c], scene)
            cells = {x: (k, n) for x, k, n in c}
            md.append("| %s | " % cell(scene) + " | ".join(fmt_rate(*cells.get(x, (0, 0))) for x in xs_all) + " |")
        md.append("")
        ax.set_title("%s (%s)" % (title, engine))
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.set_ylim(-0.05, 1.05)
        ax.grid(True, alpha=0.3)
        ax.legend()
    save(fig, path)
    plt.close(fig)
    return True


def figure_engines(plt, rows, engines_exec, out, md):
    krrt = [r for r in rows if r["planner"] == "krrt"]
    scenes = sorted({scene_of(r) for r in krrt})
    engines = sorted({r["engine"] for r in krrt})
    if not scenes:
        return
    md.append("## Engine comparison (KRRT, all parameter values pooled)\n")
    md.append("| scene | engine | planning success | median planning time (s, solved) | "
              "execution success (own engine) | engine-step share of CPU |")
    md.append("|---|---|---|---|---|---|")
    fig, axes = plt.subplots(1, 3, figsize=(15, 4))
    width = 0.8 / max(1, len(engines))
    for ei, engine in enumerate(engines):
        ps, times, ex = [], [], []
        for si, scene in enumerate(scenes):
            sel = [r for r in krrt if r["engine"] == engine and scene_of(r) == scene]
            k = sum(1 for r in sel if r["solved"] == "1")
            n = len(sel)
            solved_t = [float(r["planning_time"]) for r in sel if r["solved"] == "1"]
            ek = sum(own_engine_execution(r)[0] for r in sel)
            en = sum(own_engine_execution(r)[1] for r in sel)
            step = sum(num(r, "engine_step_time") or 0 for r in sel)
            cpu = sum(num(r, "cpu_time") or 0 for r in sel)
            ps.append((k, n))
            times.append(statistics.median(solved_t) if solved_t else float("nan"))
            ex.append((ek, en))
            md.append("| %s | %s | %s | %s | %s | %s |" % (
                cell(scene), engine, fmt_rate(k, n),
                "%.2f" % times[-1] if solved_t else "n/a", fmt_rate(ek, en),
                "%.0f%%" % (100 * step / cpu) if cpu > 0 else "n/a"))
        xs = [i + ei * width for i in range(len(scenes))]
        for ax, data in ((axes[0], ps), (axes[2], ex)):
            ys = [k / n if n else 0 for k, n in data]
            lo = [yerr(k, n)[0] for k, n in data]
            hi = [yerr(k, n)[1] for k, n in data]
            ax.bar(xs, ys, width, yerr=[lo, hi], capsize=3, label=engine)
        axes[1].bar(xs, times, width, label=engine)
    for ax, title in zip(axes, ("planning success", "median planning time (s)", "execution success (own engine)")):
        ax.set_xticks([i + width * (len(engines) - 1) / 2 for i in range(len(scenes))])
        ax.set_xticklabels(scenes)
        ax.set_title(title)
        ax.grid(True, axis="y", alpha=0.3)
        ax.legend()
    axes[0].set_ylim(0, 1.05)
    axes[2].set_ylim(0, 1.05)
    save(fig, os.path.join(out, "engine_comparison.png"))
    plt.close(fig)
    md.append("")

    # Transfer matrix: plan engine x execution engine, per scene, over every executed KRRT plan.
    if not engines_exec:
        return
    md.append("## Transfer matrix (KRRT plans: rows = plan engine, columns = execution engine)\n")
    fig, axes = plt.subplots(1, len(scenes), figsize=(4.5 * len(scenes), 3.8), squeeze=False, constrained_layout=True)
    for ax, scene in zip(axes[0], scenes):
        md.append("Scene **%s**\n" % scene)
        md.append("| plan \\ execute | " + " | ".join(engines_exec) + " |")
        md.append("|---|" + "---|" * len(engines_exec))
        grid = []
        for pe in engines:
            line = []
            cells = []
            for xe in engines_exec:
                sel = [r for r in krrt if r["engine"] == pe and scene_of(r) == scene and r["solved"] == "1"]
                k = sum(exec_tally(r, xe)[0] for r in sel)
                n = sum(exec_tally(r, xe)[1] for r in sel)
                line.append(k / n if n else float("nan"))
                cells.append(fmt_rate(k, n))
            grid.append(line)
            md.append("| %s | " % pe + " | ".join(cells) + " |")
        md.append("")
        im = ax.imshow(grid, vmin=0, vmax=1, cmap="viridis")
        ax.set_xticks(range(len(engines_exec)))
        ax.set_xticklabels(engines_exec)
        ax.set_yticks(range(len(engines)))
        ax.set_yticklabels(engines)
        ax.set_xlabel("executed in")
        ax.set_ylabel("planned in")
        ax.set_title(scene)
        for i, line in enumerate(grid):
            for j, v in enumerate(line):
                ax.text(j, i, "n/a" if math.isnan(v) else "%.0f%%" % (100 * v), ha="center", va="center",
                        color="white" if not math.isnan(v) and v < 0.6 else "black")
    fig.colorbar(im, ax=axes[0].tolist(), shrink=0.8, label="execution success")
    save(fig, os.path.join(out, "transfer_matrix.png"))
    plt.close(fig)
    failure_table(krrt, scenes, engines, engines_exec, md)


def exec_failures(r, engine):
    # exec_<engine>_failures: "reason:count" joined by ';' (absent in sweeps recorded before it).
    out = {}
    column = "exec_%s_task_failures" if task_judged(r, engine) else "exec_%s_failures"
    for item in (r.get(column % engine) or "").split(";"):
        reason, _, count = item.rpartition(":")
        if reason:
            out[reason] = out.get(reason, 0) + int(count)
    return out


def failure_table(krrt, scenes, engines, engines_exec, md):
    # Why the executions of the transfer matrix failed, per cell: the validity reason of each
    # failed trial (the first invalid state, or goal_not_reached).
    # Sweeps recorded before the failures column have none: no table rather than a table of "-".
    if not krrt or not any(("exec_%s_failures" % e) in krrt[0] for e in engines_exec):
        return
    lines = []
    for scene in scenes:
        for pe in engines:
            sel = [r for r in krrt if r["engine"] == pe and scene_of(r) == scene and r["solved"] == "1"]
            for xe in engines_exec:
                k = sum(exec_tally(r, xe)[0] for r in sel)
                n = sum(exec_tally(r, xe)[1] for r in sel)
                if n == 0:
                    continue
                total = {}
                for r in sel:
                    for reason, c in exec_failures(r, xe).items():
                        total[reason] = total.get(reason, 0) + c
                reasons = ", ".join("%s %d" % (x, c) for x, c in sorted(total.items(), key=lambda t: (-t[1], t[0])))
                lines.append("| %s | %s | %s | %d/%d | %s |" % (cell(scene), pe, xe, n - k, n, reasons or "-"))
    if not lines:
        return
    md.append("## Why executions failed (KRRT plans; failed trials by reason)\n")
    md.append("| scene | plan engine | executed in | failed / trials | reasons |")
    md.append("|---|---|---|---|---|")
    md.extend(lines)
    md.append("")


def figure_baselines(plt, rows, out, md):
    planners = sorted({r["planner"] for r in rows}, key=lambda p: (p != "krrt", p))
    if len(planners) < 2:
        return
    scenes = sorted({scene_of(r) for r in rows})
    md.append("## KRRT and the baselines (all runs of each planner; execution in the plan's engine)\n")
    md.append("| scene | planner | engine | planning success | execution success of computed plans | "
              "task success (planned and executed) |")
    md.append("|---|---|---|---|---|---|")
    fig, axes = plt.subplots(1, 2, figsize=(12, 4))
    width = 0.8 / len(planners)
    for pi, planner in enumerate(planners):
        ps, ts = [], []
        for scene in scenes:
            sel = [r for r in rows if r["planner"] == planner and scene_of(r) == scene]
            k = sum(1 for r in sel if r["solved"] == "1")
            ek = sum(own_engine_execution(r)[0] for r in sel)
            en = sum(own_engine_execution(r)[1] for r in sel)
            # Task success: a query counts as one trial per execution; unsolved queries fail every
            # one of their would-be executions (trials taken from the solved ones' count).
            per = max([own_engine_execution(r)[1] for r in sel] + [0])
            tn = en + (len(sel) - k) * per
            ps.append((k, len(sel)))
            ts.append((ek, tn))
            for engine in sorted({r["engine"] for r in sel}):
                es = [r for r in sel if r["engine"] == engine]
                kk = sum(1 for r in es if r["solved"] == "1")
                eek = sum(own_engine_execution(r)[0] for r in es)
                een = sum(own_engine_execution(r)[1] for r in es)
                pp = max([own_engine_execution(r)[1] for r in es] + [0])
                md.append("| %s | %s | %s | %s | %s | %s |" % (
                    cell(scene), planner, engine, fmt_rate(kk, len(es)), fmt_rate(eek, een),
                    fmt_rate(eek, een + (len(es) - kk) * pp) if pp else "n/a"))
        xs = [i + pi * width for i in range(len(scenes))]
        for ax, data in ((axes[0], ps), (axes[1], ts)):
            ys = [k / n if n else 0 for k, n in data]
            lo = [yerr(k, n)[0] for k, n in data]
            hi = [yerr(k, n)[1] for k, n in data]
            ax.bar(xs, ys, width, yerr=[lo, hi], capsize=3, label=planner)
    for ax, title in zip(axes, ("planning success", "task success (planned, then executed)")):
        ax.set_xticks([i + width * (len(planners) - 1) / 2 for i in range(len(scenes))])
        ax.set_xticklabels(scenes)
        ax.set_ylim(0, 1.05)
        ax.set_title(title)
        ax.grid(True, axis="y", alpha=0.3)
        ax.legend()
    save(fig, os.path.join(out, "baselines.png"))
    plt.close(fig)
    md.append("")


def status_table(rows, md):
    md.append("## Runs\n")
    # Seeds per configuration (run id without its seed): a sweep stopped early shows it here.
    per_config = defaultdict(int)
    for r in rows:
        per_config[r["id"].rsplit("/", 1)[0]] += 1
    if per_config:
        md.append("%d configurations, %d to %d seeds each.\n" % (
            len(per_config), min(per_config.values()), max(per_config.values())))
    counts = defaultdict(lambda: defaultdict(int))
    statuses = set()
    for r in rows:
        counts[(r["experiment"], r["planner"], r["engine"])][r["status"]] += 1
        statuses.add(r["status"])
    statuses = sorted(statuses)
    md.append("| experiment | planner | engine | " + " | ".join(statuses) + " | median wall time (s) |")
    md.append("|---|---|---|" + "---|" * len(statuses) + "---|")
    for key in sorted(counts):
        walls = [float(r["wall_time"]) for r in rows if (r["experiment"], r["planner"], r["engine"]) == key]
        md.append("| %s | %s | %s | " % tuple(cell(k) for k in key) + " | ".join(str(counts[key][s]) for s in statuses) +
                  " | %.2f |" % statistics.median(walls))
    errors = [r for r in rows if r["status"] in ("error", "crash")]
    if errors:
        md.append("\nFailed runs (first 20):\n")
        for r in errors[:20]:
            md.append("- `%s`: %s: %s" % (r["id"], r["status"], r["error"]))
    md.append("")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv", nargs="+", help="results CSV files (shards may be given separately)")
    ap.add_argument("--out", required=True, help="directory for the PNGs and summary.md")
    ap.add_argument("--name", default="sweep", help="sweep name for the summary title")
    ap.add_argument("--note", default="", help="text placed under the summary title (e.g. how a sweep was reduced)")
    ap.add_argument("--rows", help="file of 'path<TAB>line' pairs: report only these rows (kpmp bench passes the "
                    "rows it reports, leaving out rows of other runs and repeats)")
    args = ap.parse_args()

    # Empty panels (a configuration without valid runs) make numpy warn about all-NaN data.
    warnings.simplefilter("ignore", RuntimeWarning)
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:
        sys.exit("plots.py needs matplotlib (Debian: apt-get install python3-matplotlib; run it with "
                 "/usr/bin/python3): %s" % e)

    keep = None
    if args.rows:
        with open(args.rows) as f:
            keep = {(p, int(n)) for p, n in (l.rstrip("\n").rsplit("\t", 1) for l in f if l.strip())}
    header, rows = read_rows(args.csv, keep)
    os.makedirs(args.out, exist_ok=True)
    md = ["# Benchmark summary: %s\n" % args.name]
    if args.note:
        md.append(args.note + "\n")
    md.append("%d runs from %s. Rates are shown as `rate [95%% Wilson interval] (successes/trials)`.\n"
              % (len(rows), ", ".join(os.path.basename(p) for p in args.csv)))
    engines_exec = exec_engines(header)
    if engines_exec:
        md.append("Executions are judged by the task's failures (kpmp execute's default: a hit fixed object or "
                  "target, a fall, an object on the target, a moved target, a missed grasp, the robot's limits, an "
                  "engine error), with every planning rule's verdict in the CSV's exec_E_successes columns."
                  if any(("exec_%s_task_successes" % e) in header for e in engines_exec) else
                  "Executions are judged by every planning rule (recorded before the task judge).")
        md.append("")
    failed = [r for r in rows if r["status"] in ("error", "crash")]
    if failed:
        md.append("**%d run(s) ended in error or crash and are left out of every rate below** (they "
                  "measure the software, not the planner); see *Runs* at the end.\n" % len(failed))
    all_rows, rows = rows, [r for r in rows if r["status"] not in ("error", "crash")]
    figure_sweep(plt, rows, "bias", planning_success, "bias B", "planning success rate",
                 "Fig. 6a: planning success vs B", os.path.join(args.out, "fig6a_planning_success_vs_bias.png"),
                 md, "Fig. 6a: KRRT planning success vs bias B")
    figure_sweep(plt, rows, "robustness_threshold", own_engine_execution, "robustness threshold R",
                 "execution success rate", "Fig. 6b: execution success vs R",
                 os.path.join(args.out, "fig6b_execution_success_vs_R.png"), md,
                 "Fig. 6b: execution success of computed KRRT plans vs robustness threshold R")
    figure_engines(plt, rows, engines_exec, args.out, md)
    figure_baselines(plt, rows, args.out, md)
    status_table(all_rows, md)

    path = os.path.join(args.out, "summary.md")
    fd, tmp = tempfile.mkstemp(prefix=".summary", suffix=".md", dir=args.out)
    with os.fdopen(fd, "w") as f:
        f.write("\n".join(md) + "\n")
    publish(tmp, path)
    print("wrote %s and plots in %s" % (path, args.out))


if __name__ == "__main__":
    main()
