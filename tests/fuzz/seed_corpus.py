#!/usr/bin/python3
"""Writes the seed corpus of tests/fuzz/fuzz_requests.cpp into a folder.

Each seed is one byte naming the target (TARGETS below, in the order of the fuzz target's enum
Target) and then its input: for the pre-routing checks an HTTP request head ("METHOD PATH
VERSION", then "Name: value" lines), for every other target a JSON request body. The bodies are
openapi.yaml's request examples (of the operation and of its schema), the built-in files of data/
(cars, regulation sets, tracks, grids) and, when the shared data is beside the checkout, a
racing line and a telemetry lap cut down to a few kilobytes. The dictionary holds the member
names and enum values of the contract. Needs Debian's python3-yaml.

    seed_corpus.py --spec openapi.yaml --data data --shared ../shared --out DIR [--dict FILE]
"""
import argparse
import csv
import hashlib
import io
import json
import pathlib
import sys

import yaml

# Target number by request: the pre-routing checks, then the POST operations.
TARGETS = [
    "request",
    "/v1/laps",
    "/v1/plans",
    "/v1/sweeps",
    "/v1/mpc/sessions",
    "/v1/mpc/sessions/{id}/laps",
    "/v1/maps",
    "/v1/maps/{id}/eval",
    "/v1/batches",
    "/v1/tracks",
    "/v1/cars",
    "/v1/regulations",
    "/v1/cars/fits",
    "grid",
]

# Request heads beside those of every operation: the limits and access checks' edge cases.
REQUEST_HEADS = [
    "POST /v1/plans HTTP/1.1\nHost: localhost\nContent-Length: 12\nContent-Length: 12\n",
    "GET /v1/plans HTTP/1.1\nHost: [::1]:8080\nContent-Length: 99999999999999999999\n",
    "GET /healthz HTTP/1.0\n",
    "POST /v1/plans HTTP/1.1\nHost: evil.example\nContent-Length: 2\n",
    "OPTIONS /v1/plans/0123 HTTP/1.1\nHost: 127.0.0.1\nOrigin: https://dashboard.example\n"
    "Access-Control-Request-Method: POST\nAccess-Control-Request-Headers: content-type\n",
    "POST /v1/plans HTTP/1.1\nHost: 127.0.0.1\nOrigin: https://other.example\n"
    "Content-Type: application/json\nContent-Length: 2\n",
    "DELETE /v1/plans HTTP/1.1\nHost: 127.0.0.1\n",
]


def deref(spec, node):
    """Follows one local $ref ("#/components/schemas/X")."""
    if isinstance(node, dict) and "$ref" in node:
        target = spec
        for part in node["$ref"].lstrip("#/").split("/"):
            target = target[part]
        return target
    return node


def examples_of(spec, operation):
    """The JSON request examples of one operation: its own and its schema's."""
    body = deref(spec, operation.get("requestBody", {}))
    content = body.get("content", {}).get("application/json", {})
    out = []
    if "example" in content:
        out.append(content["example"])
    for example in content.get("examples", {}).values():
        example = deref(spec, example)
        if "value" in example:
            out.append(example["value"])
    schema = deref(spec, content.get("schema", {}))
    if "example" in schema:
        out.append(schema["example"])
    out.extend(schema.get("examples", []))
    return out


def cut_telemetry(path, every=8):
    """Every `every`-th row of a telemetry lap, in the columns the car fit reads."""
    rows = list(csv.DictReader(path.open()))
    keep = [c for c in ("Time", "Distance", "Speed", "Throttle", "Brake", "nGear") if c in rows[0]]
    text = io.StringIO()
    w = csv.writer(text, lineterminator="\n")
    w.writerow(keep)
    for row in rows[::every] + [rows[-1]]:
        w.writerow([row[c] for c in keep])
    return text.getvalue()


def write_dictionary(spec, path):
    """Every member name and enum value of the contract's schemas, quoted as in a body, and the
    header names the pre-routing checks read: the words the fuzzer would not guess."""
    words = set()

    def walk(node):
        if isinstance(node, dict):
            for name in node.get("properties", {}):
                words.add(json.dumps(name))
            for value in node.get("enum", []):
                if isinstance(value, str):
                    words.add(json.dumps(value))
            for v in node.values():
                walk(v)
        elif isinstance(node, list):
            for v in node:
                walk(v)

    walk(spec)
    words.update(["Content-Length: ", "Content-Type: application/json", "Transfer-Encoding: ",
                  "Authorization: Bearer ", "Host: ", "Origin: ", "Access-Control-Request-Method: ",
                  "OPTIONS ", "POST ", "GET ", " HTTP/1.0", "null", "true", "false", "1e400", "-0",
                  "\\u0000"])
    with path.open("w") as out:
        for i, word in enumerate(sorted(words)):
            escaped = word.replace("\\", "\\\\").replace('"', '\\"')
            out.write(f'w{i}="{escaped}"\n')


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--spec", required=True, type=pathlib.Path)
    parser.add_argument("--data", required=True, type=pathlib.Path)
    parser.add_argument("--shared", type=pathlib.Path)
    parser.add_argument("--out", required=True, type=pathlib.Path)
    parser.add_argument("--dict", type=pathlib.Path, help="also write a libFuzzer dictionary")
    args = parser.parse_args()
    spec = yaml.safe_load(args.spec.read_text())
    args.out.mkdir(parents=True, exist_ok=True)
    count = 0

    def seed(target, payload):
        nonlocal count
        data = bytes([TARGETS.index(target)]) + payload
        (args.out / hashlib.sha1(data).hexdigest()).write_bytes(data)
        count += 1

    def seed_json(target, doc):
        seed(target, json.dumps(doc).encode())

    for path, operations in spec["paths"].items():
        for method, operation in operations.items():
            if not isinstance(operation, dict) or method not in ("get", "post", "put", "delete"):
                continue
            concrete = path.replace("{id}", "0123456789abcdef").replace("{n}", "0")
            examples = examples_of(spec, operation) if method == "post" else []
            # The request head the pre-routing checks see, with and without a body.
            head = f"{method.upper()} {concrete} HTTP/1.1\nHost: 127.0.0.1:8080\nAccept: */*\n"
            seed("request", head.encode())
            for example in examples[:1]:
                length = len(json.dumps(example))
                seed("request", (head + f"Content-Type: application/json; charset=utf-8\n"
                                 f"Content-Length: {length}\nAuthorization: Bearer fuzz-token\n")
                     .encode())
                seed("request", (head + "Content-Type: application/json\n"
                                 "Transfer-Encoding: chunked\n").encode())
            if path in TARGETS:
                for example in examples:
                    seed_json(path, example)
    for head in REQUEST_HEADS:
        seed("request", head.encode())

    for car in sorted((args.data / "cars").glob("*.json")):
        seed_json("/v1/cars", json.loads(car.read_text()))
    for rules in sorted((args.data / "regulations").glob("*.json")):
        seed_json("/v1/regulations", json.loads(rules.read_text()))
    for grid in sorted((args.data / "grids").glob("*.json")):
        doc = json.loads(grid.read_text())
        seed_json("grid", doc)
        seed_json("/v1/maps", {"track": "bahrain", "grid": doc})
    for track in sorted((args.data / "tracks").glob("*.json")):
        seed_json("/v1/tracks", {"name": track.stem, "segments": json.loads(track.read_text())})
    if args.shared:
        lines = sorted((args.shared / "tracks" / "racelines").glob("*.csv"),
                       key=lambda p: p.stat().st_size)
        if lines:
            seed_json("/v1/tracks", {"name": lines[0].stem, "csv": lines[0].read_text()})
        lap = args.shared / "telemetry" / "sakhir-2026-test-fastest-lap.csv"
        if lap.exists():
            measured = {"name": "fastest", "mass_kg": 770, "battery_mj": -2,
                        "battery_init_mj": 4, "telemetry_csv": cut_telemetry(lap)}
            seed_json("/v1/cars/fits", {"track": "bahrain", "car": "f1-2021",
                                        "regulations": "f1-2014-2021", "nlp": False,
                                        "laps": [measured]})
    if args.dict:
        write_dictionary(spec, args.dict)
    print(f"seed_corpus: {count} seeds in {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
