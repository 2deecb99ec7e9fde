#!/usr/bin/env python3
"""2D roadmaps against the 3D extrusion of the same floor plans (docs/benchmarks.md, "2D").

For each plan: `voxroad build PLAN --2d` and `voxroad build PLAN` (extruded 2.5 m, floor and
ceiling occupied), each timed with /usr/bin/time for its peak memory; then the same queries on
both: pairs of the 2D regions' interior points (a fixed seed), planned at X Y on the 2D roadmap
and at X Y 1.25 (mid-storey) on the 3D one. Prints a table and writes JSON.

  scripts/bench_2d.py --voxroad build/apps/voxroad --maps ../shared/maps/floorplans \\
      [--queries 50] [--seed 1] [--json out.json] [--work DIR] [PLAN ...]
"""
import argparse
import json
import os
import random
import re
import statistics
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET

PLANS = [
    ("nav2/tb3_sandbox.yaml", []),
    ("aws_small_house/map.yaml", []),
    ("aws_bookstore/map.yaml", []),
    ("aws_small_warehouse/map.yaml", []),
    ("nav2/depot.yaml", []),
    ("willow_garage/willow-full.yaml", []),
    ("upo_lab/robbi_1.yaml", []),
    ("radish_slam/intel.pgm", ["--resolution", "0.05"]),
    ("willow_garage/willow-full-0.05.yaml", []),
]
STOREY_MID_Z_M = 1.25


def run(cmd):
    return subprocess.run(cmd, check=False, capture_output=True, text=True)


def build(voxroad, plan, extra, out, stats):
    cmd = ["/usr/bin/time", "-v", voxroad, "build", plan, *extra, "-o", out, "--json", stats,
           "-q"]
    p = run(cmd)
    if p.returncode != 0:
        sys.exit(f"bench_2d: {' '.join(cmd)} failed:\n{p.stderr}")
    rss_kb = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", p.stderr).group(1))
    with open(stats) as f:
        s = json.load(f)
    return {"regions": s["regions"], "edges": s["edges"], "total_ms": s["total_ms"],
            "volume_coverage": s["volume_coverage"], "components": s["graph_components"],
            "status": s["status"], "peak_rss_mb": rss_kb / 1024.0, "dims": s["dims"]}


def interior_points(voxroad, roadmap, work):
    graphml = os.path.join(work, "regions.graphml")
    p = run([voxroad, "export", roadmap, "-f", "graphml", "-o", graphml, "-q"])
    if p.returncode != 0:
        sys.exit(f"bench_2d: export of {roadmap} failed:\n{p.stderr}")
    ns = {"g": "http://graphml.graphdrawing.org/xmlns"}
    root = ET.parse(graphml).getroot()
    key = next(k.get("id") for k in root.findall("g:key", ns)
               if k.get("attr.name") == "interior_point_m")
    points = []
    for node in root.iter("{http://graphml.graphdrawing.org/xmlns}node"):
        for d in node.findall("g:data", ns):
            if d.get("key") == key:
                x, y, _ = (float(v) for v in d.text.split())
                points.append((x, y))
    return points


def plan(voxroad, roadmap, a, b, work):
    out = os.path.join(work, "plan.json")
    p = run([voxroad, "plan", roadmap, "--from", *map(repr, a), "--to", *map(repr, b), "--json",
             out, "-q"])
    if p.returncode not in (0, 3):
        sys.exit(f"bench_2d: plan on {roadmap} failed ({p.returncode}):\n{p.stderr}")
    with open(out) as f:
        r = json.load(f)
    return r["status"], r["length_m"], r["total_ms"]


def bench_plan(args, rel, extra, work):
    path = os.path.join(args.maps, rel)
    name = rel
    rm2, rm3 = os.path.join(work, "2d.vrm"), os.path.join(work, "3d.vrm")
    b2 = build(args.voxroad, path, ["--2d", *extra], rm2, os.path.join(work, "2d.json"))
    b3 = build(args.voxroad, path, extra, rm3, os.path.join(work, "3d.json"))
    points = interior_points(args.voxroad, rm2, work)
    rng = random.Random(args.seed)
    queries = []
    for _ in range(args.queries):
        a, b = rng.choice(points), rng.choice(points)
        s2, l2, t2 = plan(args.voxroad, rm2, a, b, work)
        s3, l3, t3 = plan(args.voxroad, rm3, (*a, STOREY_MID_Z_M), (*b, STOREY_MID_Z_M), work)
        queries.append({"from": a, "to": b, "status_2d": s2, "length_2d_m": l2, "ms_2d": t2,
                        "status_3d": s3, "length_3d_m": l3, "ms_3d": t3})
    both = [q for q in queries if q["status_2d"] == "solved" and q["status_3d"] == "solved"]
    ratios = [q["length_3d_m"] / q["length_2d_m"] for q in both if q["length_2d_m"] > 0]
    summary = {
        "map": name, "build_2d": b2, "build_3d": b3, "queries": len(queries),
        "solved_2d": sum(q["status_2d"] == "solved" for q in queries),
        "solved_3d": sum(q["status_3d"] == "solved" for q in queries),
        "mean_length_2d_m": statistics.mean([q["length_2d_m"] for q in both]) if both else 0.0,
        "mean_length_3d_m": statistics.mean([q["length_3d_m"] for q in both]) if both else 0.0,
        "median_length_ratio": statistics.median(ratios) if ratios else 0.0,
        "max_length_ratio": max(ratios) if ratios else 0.0,
        "min_length_ratio": min(ratios) if ratios else 0.0,
        "median_ms_2d": statistics.median([q["ms_2d"] for q in both]) if both else 0.0,
        "median_ms_3d": statistics.median([q["ms_3d"] for q in both]) if both else 0.0,
        "query_list": queries,
    }
    return summary


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--voxroad", required=True)
    ap.add_argument("--maps", required=True, help="the floorplans folder of the shared maps")
    ap.add_argument("--queries", type=int, default=50)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--json")
    ap.add_argument("--work", help="folder for the roadmaps (default: a temporary one)")
    ap.add_argument("plans", nargs="*", help="plans (relative to --maps) instead of the list")
    args = ap.parse_args()
    plans = [(p, next((e for r, e in PLANS if r == p), [])) for p in args.plans] or PLANS
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        work = args.work or tmp
        os.makedirs(work, exist_ok=True)
        for rel, extra in plans:
            rows.append(bench_plan(args, rel, extra, work))
            r = rows[-1]
            print(f"| `{r['map']}` | {r['build_2d']['regions']:,} / {r['build_3d']['regions']:,} "
                  f"| {r['build_2d']['edges']:,} / {r['build_3d']['edges']:,} "
                  f"| {r['build_2d']['total_ms'] / 1000:.2f} / {r['build_3d']['total_ms'] / 1000:.2f} "
                  f"| {r['build_2d']['peak_rss_mb']:,.0f} / {r['build_3d']['peak_rss_mb']:,.0f} "
                  f"| {r['solved_2d']} / {r['solved_3d']} of {r['queries']} "
                  f"| {r['mean_length_2d_m']:.2f} / {r['mean_length_3d_m']:.2f} "
                  f"| {r['min_length_ratio']:.3f} / {r['median_length_ratio']:.3f} / "
                  f"{r['max_length_ratio']:.3f} "
                  f"| {r['median_ms_2d']:.3f} / {r['median_ms_3d']:.3f} |", flush=True)
    if args.json:
        tmp_path = args.json + ".tmp"
        with open(tmp_path, "w") as f:
            json.dump({"benchmark": "2d_vs_3d", "queries_per_map": args.queries,
                       "seed": args.seed, "storey_mid_z_m": STOREY_MID_Z_M, "maps": rows}, f,
                      indent=1)
        os.replace(tmp_path, args.json)


if __name__ == "__main__":
    main()
