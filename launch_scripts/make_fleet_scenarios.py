#!/usr/bin/env python3
"""Writes the shipped fleet scenarios (docs/scenario.md, "Fleets") from the single-pair ones.

  scenarios/isr_fleet_3x2.json  the paper's case study (isr_paper.json) split into three UAV
                                tours and two UGVs
  scenarios/fleet_8x3.json      8 UAVs and 3 UGVs over the grid42.json road grid, for scale

Deterministic (a fixed seed, coordinates rounded to metres): running it again rewrites the same
files. Usage: launch_scripts/make_fleet_scenarios.py [--check]  (--check: exit 1 when a file
differs from what it would write, writing nothing).
"""
import json
import math
import random
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SC = ROOT / "scenarios"


def load(name):
    with open(SC / f"{name}.json") as f:
        return json.load(f)


def isr_fleet_3x2():
    paper = load("isr_paper")
    uav = paper["uav"]
    pts, tour = uav["task_points"], uav["tour"]
    start = tour[0]
    inner = tour[1:-1]  # the 18 task points between the start and the return to it
    third = len(inner) // 3
    uavs = []
    # uav1 flies the first third, uav2 the last, uav3 the middle one: the round-robin binding of
    # the independent-pairs baseline (UAV i -> UGV i mod 2) then gives each a UGV that can reach
    # it (the middle third goes south, the last east of the start).
    for i, part_index in enumerate((0, 2, 1)):
        part = inner[part_index * third:(part_index + 1) * third]
        own = [pts[start]] + [pts[k] for k in part]
        uavs.append({
            "id": f"uav{i + 1}",
            "task_points": own,
            "tour": [0] + list(range(1, len(own))) + [0],
            "battery_j": uav["battery_j"],
            "speed_best_endurance_mps": uav["speed_best_endurance_mps"],
            "speed_best_range_mps": uav["speed_best_range_mps"],
        })
    ugv = paper["ugv"]  # ugv1: the paper's patrol r16 -> r14 -> r32; ugv2: its south-east half, from r32
    ugvs = [
        {"id": "ugv1", "speed_mps": ugv["speed_mps"], "task_nodes": ugv["task_nodes"], "start_node": ugv["start_node"],
         "chargers": 1},
        {"id": "ugv2", "speed_mps": ugv["speed_mps"], "task_nodes": ["r32", "r14"], "start_node": "r32", "chargers": 1},
    ]
    return {
        "name": "isr_fleet_3x2",
        "description": "The paper's ISR case study (isr_paper.json) as a fleet: its 18 task points after the start, "
                       "in the paper's tour order, split into contiguous thirds, one tour per UAV, each from the "
                       "paper's start point and back to it (uav1: tour points 1-6, uav2: 7-12, uav3: 13-18); ugv1 "
                       "patrols the paper's r16 -> r14 -> r32 from r16, ugv2 the south-east half of it, r32 <-> r14, "
                       "from r32. Written by launch_scripts/make_fleet_scenarios.py.",
        "road_network": paper["road_network"],
        "uavs": uavs,
        "ugvs": ugvs,
        "recharge_s": paper["recharge_s"],
        "energy_model": paper["energy_model"],
        "planning": paper["planning"],
    }


def fleet_8x3():
    grid = load("grid42")
    nodes = {n["id"]: (n["x"], n["y"]) for n in grid["road_network"]["nodes"]}
    # Three UGVs, each patrolling a rectangle of the 7 x 6 grid (node g<row>_<col>): west, centre, east.
    patrols = [
        ["g1_0", "g1_2", "g4_2", "g4_0"],
        ["g1_2", "g1_4", "g4_4", "g4_2"],
        ["g1_4", "g1_6", "g4_6", "g4_4"],
    ]
    ugvs = [{"id": f"ugv{j + 1}", "speed_mps": grid["ugv"]["speed_mps"], "task_nodes": p, "start_node": p[0],
             "chargers": 1} for j, p in enumerate(patrols)]
    rng = random.Random(20261222)
    uav = grid["uav"]
    uavs = []
    for i in range(8):
        # UAV i works over the rectangle of UGV i mod 3 (the independent-pairs binding), from a
        # base on that rectangle's lower edge; 5 or 6 task points around the rectangle's centre.
        p = patrols[i % 3]
        xs = [nodes[n][0] for n in p]
        ys = [nodes[n][1] for n in p]
        x0, x1, y0, y1 = min(xs), max(xs), min(ys), max(ys)
        base = [round(x0 + (x1 - x0) * (0.25 + 0.25 * (i // 3))), round(y0 - 500.0)]
        count = 5 + i % 2
        cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
        pts = []
        for k in range(count):
            a = 2 * math.pi * (k + rng.uniform(0.1, 0.9)) / count
            r = rng.uniform(0.45, 0.95)
            pts.append([round(cx + r * (x1 - x0) / 2 * math.cos(a) * 1.2), round(cy + r * (y1 - y0) / 2 * math.sin(a) * 1.2)])
        own = [base] + pts
        uavs.append({
            "id": f"uav{i + 1}",
            "task_points": [[float(x), float(y)] for x, y in own],
            "tour": [0] + list(range(1, len(own))) + [0],
            "battery_j": uav["battery_j"],
            "speed_best_endurance_mps": uav["speed_best_endurance_mps"],
            "speed_best_range_mps": uav["speed_best_range_mps"],
        })
    planning = dict(grid["planning"])
    return {
        "name": "fleet_8x3",
        "description": "8 UAVs and 3 UGVs over the grid42.json road grid (42 nodes, 71 edges), for scale: each UGV "
                       "patrols a rectangle of the grid (west, centre, east); UAV i flies 5 or 6 task points around "
                       "the rectangle of UGV i mod 3 from a base below it (random points, seed 20261222). isr_paper's "
                       "battery, speeds and energy model. Written by launch_scripts/make_fleet_scenarios.py.",
        "road_network": grid["road_network"],
        "uavs": uavs,
        "ugvs": ugvs,
        "recharge_s": grid["recharge_s"],
        "energy_model": grid["energy_model"],
        "planning": planning,
    }


def main():
    check = "--check" in sys.argv[1:]
    stale = []
    for name, doc in (("isr_fleet_3x2", isr_fleet_3x2()), ("fleet_8x3", fleet_8x3())):
        text = json.dumps(doc, indent=1) + "\n"
        path = SC / f"{name}.json"
        if check:
            if not path.exists() or path.read_text() != text:
                stale.append(str(path))
        else:
            path.write_text(text)
            print(f"wrote {path}")
    if stale:
        print("make_fleet_scenarios: out of date: " + ", ".join(stale), file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
