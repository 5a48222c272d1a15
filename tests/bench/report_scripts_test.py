#!/usr/bin/env python3
"""The report scripts' CSV reading: shards written before the task judge's columns and after
read together (separately or concatenated), and one table never mixes the two judges.

    python3 tests/bench/report_scripts_test.py SOURCE_DIR
"""
import contextlib
import csv
import io
import os
import subprocess
import sys
import tempfile


def write(path, header, rows):
    with open(path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(header)
        for r in rows:
            w.writerow([r.get(c, "") for c in header])


def main(source):
    sys.path.insert(0, os.path.join(source, "bench"))
    import plots  # noqa: E402  (the script's own reader)

    # A recorded sweep from before the task columns: split into an old shard and a new one.
    recorded = os.path.join(source, "bench", "results", "planner_table_settled", "results.csv")
    with open(recorded, newline="") as f:
        reader = csv.DictReader(f)
        old_header = list(reader.fieldnames)
        rows = list(reader)
    assert not any(plots.is_task_column(c) for c in old_header), old_header
    engines = plots.exec_engines(old_header)
    assert engines == ["bullet", "ode"], engines
    new_header = list(old_header)
    for e in engines:
        at = new_header.index("exec_%s_failures" % e) + 1
        new_header[at:at] = ["exec_%s_task_successes" % e, "exec_%s_task_failures" % e]
    half = len(rows) // 2
    new_rows = []
    for r in rows[half:]:
        r = dict(r)
        for e in engines:
            if r["exec_%s_trials" % e]:
                r["exec_%s_task_successes" % e] = r["exec_%s_trials" % e]  # every trial did the task
        new_rows.append(r)

    with tempfile.TemporaryDirectory() as d:
        old_csv, new_csv, merged = (os.path.join(d, n) for n in ("a.csv", "b.csv", "merged.csv"))
        write(old_csv, old_header, rows[:half])
        write(new_csv, new_header, new_rows)
        with open(merged, "w") as f:
            f.write(open(old_csv).read() + open(new_csv).read())

        header, back = plots.read_rows([new_csv])
        assert header == new_header and len(back) == len(new_rows)
        executed = [(r, e) for r in back for e in engines if r["exec_%s_trials" % e] not in ("", "0")]
        assert executed and all(plots.task_judged(r, e) for r, e in executed)
        assert all(plots.exec_tally(r, e)[0] == plots.exec_tally(r, e)[1] for r, e in executed)

        for paths in ([old_csv, new_csv], [merged]):
            err = io.StringIO()
            with contextlib.redirect_stderr(err):
                header, back = plots.read_rows(paths)
            assert len(back) == len(rows), (paths, len(back), len(rows))
            assert header == old_header, paths
            assert "judged by every planning rule" in err.getvalue(), err.getvalue()
            by_id = {r["id"]: r for r in rows}
            for r in back:
                for e in engines:
                    assert not plots.task_judged(r, e)
                    assert plots.exec_tally(r, e) == plots.exec_tally(by_id[r["id"]], e), r["id"]

        # Another sweep's header (a column fewer) is still refused.
        other = os.path.join(d, "other.csv")
        write(other, old_header[:-1], [])
        try:
            plots.read_rows([old_csv, other])
            raise AssertionError("accepted another sweep's header")
        except SystemExit as e:
            assert "header differs" in str(e), e

        # planner_table.py on a file with the task columns prints both judges.
        out = subprocess.run([sys.executable, os.path.join(source, "bench", "planner_table.py"), new_csv],
                             check=True, capture_output=True, text=True).stdout
        assert "(rules " in out, out
    # A '|' in a scene name would split its Markdown table cell; '<' would open an HTML tag.
    assert plots.cell("x|y<b>z") == "x\\|y&lt;b>z", plots.cell("x|y<b>z")
    assert plots.cell("plain_name") == "plain_name"
    print("report scripts: ok")


if __name__ == "__main__":
    main(sys.argv[1])
