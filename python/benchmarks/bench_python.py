"""Benchmarks of the Python module (docs/python.md, "Figures").

  overhead   build_roadmap on the built-in forest map and 1,000 plan calls from Python, against
             the same C++ work in the same process: the build's own total_ms (buildRoadmap's
             clock, from its first line to its last), and a C++ loop over the same queries
             (Roadmap._plan_loop_seconds) for the plans; `voxroad build --json`'s total_ms is
             shown beside them. Runs alternate.
  corridors  corridor sizes (regions, edges) at hops 0, 1, 2 for random queries on every map of
             a manifest (maps/shared_real_maps.manifest), built with the tool.

Each prints a table and writes JSON (--json). Run with the interpreter the module was built for,
PYTHONPATH=<build>/python, e.g.

  PYTHONPATH=build/python /usr/bin/python3 python/benchmarks/bench_python.py overhead \\
      --cli build/apps/voxroad --json overhead.json
"""
import argparse
import json
import os
import shlex
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import voxroad


def write_json(data, path):
    if path:
        tmp = Path(str(path) + ".tmp")
        tmp.write_text(json.dumps(data, indent=2) + "\n")
        os.replace(tmp, path)


def random_free_points(roadmap, count, rng):
    """`count` random free voxel centres of the roadmap's (inflated) occupancy."""
    cells = roadmap.occupancy().to_numpy()
    flat = cells.ravel(order="F")
    found = []
    while len(found) < count:
        linear = rng.integers(0, flat.size, size=4 * count)
        found.extend(linear[flat[linear] == 0].tolist())
    linear = np.array(found[:count])
    ijk = np.stack(np.unravel_index(linear, cells.shape, order="F"), axis=1)
    if roadmap.is_planar:
        ijk = np.column_stack([ijk, np.zeros(len(ijk), dtype=int)])
    points = np.array(roadmap.corner_m) + (ijk + 0.5) * roadmap.resolution_m
    return points[:, :2] if roadmap.is_planar else points


def connected_pairs(roadmap, count, rng):
    """`count` (start, goal) pairs of free points in the same graph component, with a path."""
    pairs = []
    while len(pairs) < count:
        a = random_free_points(roadmap, 4 * count, rng)
        b = random_free_points(roadmap, 4 * count, rng)
        for p, q in zip(a, b):
            if len(pairs) == count:
                break
            if roadmap.plan(p, q).solved:
                pairs.append((p, q))
    return np.array([p for p, _ in pairs]), np.array([q for _, q in pairs])


def overhead(args):
    grid = voxroad.forest_map()
    rows = {"python_build_ms": [], "cpp_build_ms": [], "cli_build_ms": [], "python_plans_s": [],
            "cpp_plans_s": [], "python_trivial_s": [], "cpp_trivial_s": []}
    with tempfile.TemporaryDirectory() as work:
        roadmap = voxroad.build_roadmap(grid, threads=args.threads)
        starts, goals = connected_pairs(roadmap, args.queries, np.random.default_rng(1))
        # Queries whose two ends see each other in one region: almost all of their time is
        # the call itself.
        near_starts = starts.copy()
        near_goals = starts + 1e-3
        for run in range(args.runs):
            t0 = time.perf_counter()
            built = voxroad.build_roadmap(grid, threads=args.threads)
            rows["python_build_ms"].append(1e3 * (time.perf_counter() - t0))
            rows["cpp_build_ms"].append(built.build_stats["total_ms"])
            del built  # freed outside the timed call
            stats = Path(work) / "build.json"
            subprocess.run(
                [args.cli, "build", "-o", str(Path(work) / "f.vrm"), "--threads",
                 str(args.threads), "--json", str(stats), "-q"],
                check=True, capture_output=True,
            )
            rows["cli_build_ms"].append(json.loads(stats.read_text())["total_ms"])
            t0 = time.perf_counter()
            for a, b in zip(starts, goals):
                roadmap.plan(a, b)
            rows["python_plans_s"].append(time.perf_counter() - t0)
            rows["cpp_plans_s"].append(roadmap._plan_loop_seconds(starts, goals))
            t0 = time.perf_counter()
            for a, b in zip(near_starts, near_goals):
                roadmap.plan(a, b)
            rows["python_trivial_s"].append(time.perf_counter() - t0)
            rows["cpp_trivial_s"].append(roadmap._plan_loop_seconds(near_starts, near_goals))
    med = {k: statistics.median(v) for k, v in rows.items()}
    build_ratio = med["python_build_ms"] / med["cpp_build_ms"]
    per_call_us = 1e6 * (med["python_plans_s"] - med["cpp_plans_s"]) / args.queries
    plan_ratio = med["python_plans_s"] / med["cpp_plans_s"]
    trivial_us = 1e6 * (med["python_trivial_s"] - med["cpp_trivial_s"]) / args.queries
    print(f"{'':32} {'python':>12} {'C++':>12} {'ratio':>8} {'tool':>12}")
    print(f"{'build_roadmap, forest (ms)':32} {med['python_build_ms']:12.1f} "
          f"{med['cpp_build_ms']:12.1f} {build_ratio:8.4f} {med['cli_build_ms']:12.1f}")
    print(f"{f'{args.queries} plans (s)':32} {med['python_plans_s']:12.4f} "
          f"{med['cpp_plans_s']:12.4f} {plan_ratio:8.3f}")
    print(f"overhead per plan call: {per_call_us:.2f} us "
          f"(C++ {1e6 * med['cpp_plans_s'] / args.queries:.1f} us per query); on queries of "
          f"one region: {trivial_us:.2f} us (C++ "
          f"{1e6 * med['cpp_trivial_s'] / args.queries:.2f} us per query); "
          f"medians of {args.runs} alternated runs")
    write_json({"benchmark": "python_overhead", "threads": args.threads,
                "queries": args.queries, "runs": rows, "medians": med,
                "build_ratio": build_ratio, "plan_ratio": plan_ratio,
                "plan_overhead_us_per_call": per_call_us,
                "call_overhead_us_one_region": trivial_us}, args.json)


def read_manifest(path):
    """(path, options, name) of each map line of a manifest."""
    entries = []
    for line in Path(path).read_text().splitlines():
        tokens = shlex.split(line, comments=True)
        if not tokens:
            continue
        options, name = tokens[1:], Path(tokens[0]).stem
        if name == "map":  # floor plans named map.yaml: their folder names them
            name = Path(tokens[0]).parent.name
        if "--name" in options:
            k = options.index("--name")
            name = options[k + 1]
            del options[k:k + 2]
        entries.append(((Path(path).parent / tokens[0]).resolve(), options, name))
    return entries


def corridors(args):
    results = []
    print(f"{'map':28} {'regions':>8} {'edges':>8} {'queries':>8}   "
          + "   ".join(f"k={k} regions mean/max  edges mean/max" for k in (0, 1, 2)))
    with tempfile.TemporaryDirectory() as work:
        for path, options, name in read_manifest(args.manifest):
            if not path.exists():
                print(f"{name:28} missing: {path}", file=sys.stderr)
                continue
            out = Path(work) / "map.vrm"
            subprocess.run([args.cli, "build", str(path), *options, "-o", str(out), "-q",
                            "--threads", str(args.threads)], check=True, capture_output=True)
            roadmap = voxroad.load_roadmap(str(out))
            if len(roadmap) == 0:
                continue
            rng = np.random.default_rng(7)
            sizes = {k: {"regions": [], "edges": []} for k in (0, 1, 2)}
            attempts = solved = 0
            while solved < args.queries and attempts < 20 * args.queries:
                a, b = random_free_points(roadmap, 2, rng)
                attempts += 1
                try:
                    result = roadmap.plan(a, b)
                except ValueError:
                    continue  # a free voxel in no region (centre coverage below 1)
                if not result.solved:
                    continue
                solved += 1
                for k in (0, 1, 2):
                    c = roadmap.corridor(result, hops=k)
                    sizes[k]["regions"].append(len(c))
                    sizes[k]["edges"].append(len(c.undirected_edges))
            row = {"map": name, "regions": len(roadmap), "edges": roadmap.edge_count,
                   "queries": solved, "attempts": attempts}
            cells = []
            for k in (0, 1, 2):
                r, e = np.array(sizes[k]["regions"]), np.array(sizes[k]["edges"])
                row[f"k{k}"] = {"regions_mean": float(r.mean()) if solved else 0.0,
                                "regions_max": int(r.max(initial=0)),
                                "edges_mean": float(e.mean()) if solved else 0.0,
                                "edges_max": int(e.max(initial=0))}
                cells.append(f"{row[f'k{k}']['regions_mean']:8.1f}/{row[f'k{k}']['regions_max']:<6}"
                             f"{row[f'k{k}']['edges_mean']:10.1f}/{row[f'k{k}']['edges_max']:<8}")
            print(f"{name:28} {row['regions']:8} {row['edges']:8} {solved:8}   " + " ".join(cells),
                  flush=True)
            results.append(row)
    write_json({"benchmark": "corridor_sizes", "manifest": str(args.manifest),
                "queries_per_map": args.queries, "maps": results}, args.json)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    o = sub.add_parser("overhead", help="Python against C++ on build_roadmap and plan")
    o.add_argument("--cli", required=True, help="the voxroad tool")
    o.add_argument("--runs", type=int, default=5)
    o.add_argument("--queries", type=int, default=1000)
    o.add_argument("--threads", type=int, default=1)
    o.add_argument("--json")
    o.set_defaults(run=overhead)
    c = sub.add_parser("corridors", help="corridor sizes on the maps of a manifest")
    c.add_argument("--cli", required=True, help="the voxroad tool")
    c.add_argument("--manifest", required=True)
    c.add_argument("--queries", type=int, default=100)
    c.add_argument("--threads", type=int, default=2)
    c.add_argument("--json")
    c.set_defaults(run=corridors)
    args = parser.parse_args()
    args.run(args)


if __name__ == "__main__":
    main()
