"""The runs of a flocsim sweep with one run per point, as the realistic/ plots read them."""
import json
import os


def load(path):
    with open(path) as f:
        return json.load(f)


def sweep_runs(sweep_dir, columns):
    """Per point of SWEEP_DIR/plan.json: its varied values, run id and wall time, its own
    analysis (runs/<id>/run.json of `flocsim analyze --json`), and the named columns of its
    per-frame floc series as lists. Returns (points, engine versions)."""
    plan = load(os.path.join(sweep_dir, "plan.json"))
    table = load(os.path.join(sweep_dir, "sweep.json"))
    wall = {r["point"]: r["wall_s"] for r in table["rows"]}
    out = []
    for p in plan["points"]:
        run_id = p["runs"][0]["id"]
        run = load(os.path.join(sweep_dir, "runs", run_id, "run.json"))
        names = run["floc_series_columns"]
        series = {c: [row[names.index(c)] for row in run["floc_series"]] for c in columns}
        out.append({"values": {k: float(v) for k, v in p["values"].items()}, "run": run_id,
                    "wall_s": wall.get(p["id"]), "analysis": run, "series": series})
    return out, sorted({r["flocsim_version"] for r in table["rows"]})


def write_summary(out_dir, summary, lines):
    """Writes OUT_DIR/summary.json (ending in its claims) and prints each claim's verdict, then
    the given lines."""
    with open(os.path.join(out_dir, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1)
        f.write("\n")
    for c in summary["claims"]:
        print(f"{'agrees' if c['agrees'] else 'DISAGREES'}: {c['claim']}")
    for line in lines:
        print("  " + line)
