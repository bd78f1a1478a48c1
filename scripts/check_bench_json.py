#!/usr/bin/env python3
"""Validates bench.json files against docs/bench.schema.json and checks that they passed:
`ok` is true (the planners' path costs agreed in every phase and on every graph) and every
scenario and graph was timed for every planner asked for.

usage: scripts/check_bench_json.py BENCH_JSON...
"""
import json
import os
import sys

import jsonschema


def main(paths):
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    with open(os.path.join(root, "docs", "bench.schema.json")) as f:
        schema = json.load(f)
    failed = False
    for path in paths:
        with open(path) as f:
            doc = json.load(f)
        try:
            jsonschema.validate(doc, schema)
        except jsonschema.ValidationError as e:
            print(f"{path}: schema: {e.message} at {'/'.join(map(str, e.absolute_path))}")
            failed = True
            continue
        planners = set(doc["options"]["planners"])
        problems = []
        if not doc["ok"]:
            problems.append("the planners' path costs differ")
        for s in doc["scenarios"]:
            for ph in s["phases"]:
                if {p["planner"] for p in ph["planners"]} != planners:
                    problems.append(f"{s['name']} {ph['name']}: not every planner ran")
        for g in doc["scaling"]:
            if {p["planner"] for p in g["planners"]} != planners:
                problems.append(f"graph of {g['nodes']} nodes: not every planner ran")
        for p in problems:
            print(f"{path}: {p}")
        failed = failed or bool(problems)
        if not problems:
            print(f"{path}: ok ({len(doc['scenarios'])} scenarios, {len(doc['scaling'])} graphs)")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
