#!/usr/bin/env python3
"""Rewrites the benchmark tables of docs/benchmarks.md from the JSON deploy/bench.sh writes.

    deploy/bench_tables.py DIR [PAGE]

DIR holds index.json, query.json, render.json, features.json, NAME.run.json and machine.json.
Only the regions between <!-- bench:NAME --> and <!-- /bench:NAME --> are replaced (NAME: index,
query, render, features); each becomes the command, the date, machine and load, and the table.
A missing marker is an error naming it.
"""
import json
import re
import sys
from pathlib import Path


def load(d, name):
    path = d / name
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError) as e:
        sys.exit(f"bench_tables.py: {path}: {e}")


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def f(x, digits=2):
    return "" if x is None else f"{x:.{digits}f}"


def index_tables(j):
    stages = ("decode", "read", "hash", "solve", "integrate", "features", "maps", "store")
    compute = ("solve", "integrate", "features")
    rate = {(r["size"], r["ranks"]): r["samples_per_s"] for r in j["runs"]}
    rows = []
    for r in j["runs"]:
        s = r["stages_ms"]
        total = sum(s.values())
        eff = ""
        one = rate.get((r["size"], 1))
        if r["ranks"] > 1 and one:
            eff = f(r["samples_per_s"] / (one * r["ranks"]), 3)
        rows.append([f"{r['size']} px, {r['ranks']} rank{'s' if r['ranks'] > 1 else ''}",
                     f(r["samples_per_s"], 1)] + [f(s.get(k)) for k in stages] +
                    [f"{100 * (1 - sum(s[k] for k in compute) / total):.1f} %" if total else "", eff])
    out = table(["run", "samples/s"] + list(stages) +
                ["outside solve + integrate + features", "efficiency over 1 rank"], rows)
    ceiling = {}
    for c in j.get("ceiling", []):
        ceiling.setdefault(c["ranks"], {})[c["path"]] = c["samples_per_s"]
    if ceiling:
        ms = lambda rate: f(1000 / rate, 3) if rate else ""
        crow = []
        for ranks, p in sorted(ceiling.items()):
            batch = p.get("batch", 0)
            ratio = lambda rate: f" ({rate / batch:.1f}x)" if batch else ""
            crow.append([ranks, ms(batch), ms(p.get("sst", 0)) + ratio(p.get("sst", 0)),
                         ms(p.get("sst_compactions_on_writer", 0)) +
                         ratio(p.get("sst_compactions_on_writer", 0))])
        out += ("\n\nThe writer's ceiling: rank 0's CPU ms per sample with `--skip-compute "
                "--coordinator-works no`, and the ceiling's ratio to the batch path.\n\n")
        out += table(["ranks", "batch", "sst (compactions on the workers, default)",
                      "sst, `--compactions writer`"], crow)
    return out


def query_tables(j):
    by = {}
    for r in j["results"]:
        by.setdefault(f"{r['method']}/{r['data']}", {})[(r["mode"], r["concurrency"])] = r
    conc = sorted({r["concurrency"] for r in j["results"]})
    lo = conc[0]
    rows = []
    for name, res in by.items():
        row = [f"`{name}`"]
        for c in conc:
            e = res.get(("exact", c))
            row.append(f"{f(e['p50_ms'])} / {f(e['p99_ms'])} ({f(e['cpu_p99_ms'])})" if e else "")
        brute, exact, approx = res.get(("brute", lo)), res.get(("exact", lo)), res.get(("approx", lo))
        row.append(f"{f(brute['p50_ms'], 1)} ms" if brute else "")
        row.append(f"{brute['p50_ms'] / exact['p50_ms']:.0f}x" if brute and exact and exact["p50_ms"] else "")
        row.append(f"{f(exact['candidates'], 0)} / {f(exact['refined'], 0)}" if exact else "")
        row.append(f(approx["recall"], 3) if approx else "")
        rows.append(row)
    head = (f"{j['vectors']:,} samples, {f(j['bytes_per_sample'], 0)} bytes each in memory; "
            f"set up in {f(j['setup_s'], 1)} s, loaded in {f(j['load_s'], 1)} s. Exact p50 / p99 "
            f"wall ms (CPU p99) at each concurrency c; brute force and the counters at c = {lo}.\n\n")
    return head + table(["ranking"] + [f"c = {c}" for c in conc] +
                        [f"brute force p50", "exact vs brute (p50)",
                         "candidates / exact distances", "approximate recall"], rows)


def render_tables(j):
    rows = {}
    for r in j["results"]:
        rows.setdefault((r["geometry"], r["mode"]), {})[r["cached"]] = r
    out = []
    for (geometry, mode), r in rows.items():
        u, c = r.get(False, {}), r.get(True, {})
        out.append([geometry, mode, f"{u.get('triangles', 0):,}", f(u.get("p50_ms"), 1),
                    f(u.get("p99_ms"), 1), f(c.get("p50_ms")), f(c.get("p99_ms"))])
    size = j["results"][0] if j["results"] else {}
    return (f"{size.get('width', '')} x {size.get('height', '')}; {j.get('device', '')}.\n\n" +
            table(["geometry", "mode", "triangles", "p50 ms", "p99 ms", "cached p50 ms",
                   "cached p99 ms"], out))


def features_tables(j):
    # "BM_BuildFilterSet/256/min_time:1.000": the name without the run settings.
    name = lambda b: re.sub(r"/(min_time|iterations|repeats):[^/]*", "", b["name"])
    rows = [[f"`{name(b)}`", b.get("label", ""), f"{b['cpu_time']:.3g} {b['time_unit']}"]
            for b in j["benchmarks"] if b.get("run_type", "iteration") == "iteration"]
    return table(["benchmark", "what", "CPU"], rows)


def region(d, name, body):
    run, machine = load(d, f"{name}.run.json"), load(d, "machine.json")
    return (f"```sh\n{run['command']}\n```\n\n{run['started']}, {machine['cores']} cores "
            f"({machine['cpu']}), load average {run['load']} at the start.\n\n{body}")


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    d = Path(sys.argv[1])
    page = Path(sys.argv[2] if len(sys.argv) == 3 else Path(__file__).parent.parent / "docs/benchmarks.md")
    text = page.read_text()
    makers = {"index": index_tables, "query": query_tables, "render": render_tables,
              "features": features_tables}
    for name, make in makers.items():
        pattern = re.compile(rf"(<!-- bench:{name} -->\n).*?(\n<!-- /bench:{name} -->)", re.S)
        if not pattern.search(text):
            sys.exit(f"bench_tables.py: {page} has no <!-- bench:{name} --> ... "
                     f"<!-- /bench:{name} --> region")
        body = region(d, name, make(load(d, f"{name}.json")))
        text = pattern.sub(lambda m: m.group(1) + body + m.group(2), text)
    page.write_text(text)
    print(f"bench_tables.py: rewrote {', '.join(makers)} in {page}")


if __name__ == "__main__":
    main()
