#!/usr/bin/python3
"""Checks proto/PROTOCOL.md's examples against proto/schemas/.

Every example in PROTOCOL.md is a fenced block whose info string says what it is:

    ```json request OP        a request of operation OP: must validate against schemas/OP.request.json
    ```json reply OP          its success reply: must validate against schemas/OP.reply.json
    ```json error [OP]        a failure reply: must validate against schemas/envelope.error.json
    ```json bad-request OP    a request the server refuses: must NOT validate against schemas/OP.request.json
    ```json event NAME        a stream event: must validate against schemas/stream.NAME.json (frame, closed)

A ```json block without one of these tags is an error, so no example goes unchecked. Also checked: every
schema is valid draft 2020-12 (check_schema) and every $ref in it resolves; each operation has its
schema pair and at least one request and one reply example; each event has an example; a reply or error right after a request
(the next fenced block) echoes its id, and a reply there is of the request's operation; every error code
has an example. Exits 1, naming each failure.

Needs python3-jsonschema: written for Debian 12's 4.10 (RefResolver); with jsonschema 4.18 or later it
resolves $refs through a referencing registry instead (untried here).
"""

import json
import pathlib
import re
import sys
import urllib.parse

try:
    import jsonschema
    from jsonschema import Draft202012Validator
    from jsonschema.exceptions import best_match
except ImportError:
    print("check_examples: needs the jsonschema module: apt-get install python3-jsonschema", file=sys.stderr)
    sys.exit(1)

PROTO = pathlib.Path(__file__).resolve().parent
SPEC = PROTO / "PROTOCOL.md"
SCHEMAS = PROTO / "schemas"
OPS = [
    "server.info", "humanoid.list", "humanoid.describe", "humanoid.load", "humanoid.unload",
    "pose.fk", "ik.solve", "gait.sample", "gait.report", "motion.sample", "export.bvh", "export.gltf",
    "gait.stream", "stream.update", "stream.stop",
]
EVENTS = {"frame": "stream.frame.json", "closed": "stream.closed.json"}
SHARED = ["common.json", "envelope.error.json", "motion-document.json", *EVENTS.values()]

failures = []


def fail(where, what):
    failures.append(f"{where}: {what}")


def strict_json(text):
    """json.loads refusing duplicate keys and NaN/Infinity, which are not JSON."""
    def no_duplicates(pairs):
        keys = [key for key, _ in pairs]
        for key in keys:
            if keys.count(key) > 1:
                raise ValueError(f"duplicate key {key!r}")
        return dict(pairs)

    def no_constant(name):
        raise ValueError(f"{name} is not JSON")

    return json.loads(text, object_pairs_hook=no_duplicates, parse_constant=no_constant)


def load_schemas():
    schemas = {}
    for path in sorted(SCHEMAS.glob("*.json")):
        try:
            schemas[path.name] = strict_json(path.read_text(encoding="utf-8"))
        except ValueError as error:
            fail(f"schemas/{path.name}", f"not JSON: {error}")
            continue
        try:
            Draft202012Validator.check_schema(schemas[path.name])
        except jsonschema.exceptions.SchemaError as error:
            fail(f"schemas/{path.name}", f"not a valid draft 2020-12 schema: {error.message}")
    return schemas


def resolve_pointer(document, fragment):
    node = document
    for token in fragment.lstrip("/").split("/") if fragment else []:
        token = urllib.parse.unquote(token).replace("~1", "/").replace("~0", "~")
        if isinstance(node, dict) and token in node:
            node = node[token]
        elif isinstance(node, list) and token.isdigit() and int(token) < len(node):
            node = node[int(token)]
        else:
            return False
    return True


def check_refs(name, node, schemas, at="#"):
    """Every $ref names a schema file here (relative URI) and, after '#', a JSON pointer within it."""
    if isinstance(node, dict):
        for key, value in node.items():
            if key == "$ref" and isinstance(value, str):
                target, _, fragment = value.partition("#")
                target = target or name
                if target not in schemas:
                    fail(f"schemas/{name}", f"{at}: $ref {value!r}: no schema file {target!r}")
                elif not resolve_pointer(schemas[target], fragment):
                    fail(f"schemas/{name}", f"{at}: $ref {value!r}: no {fragment!r} in {target}")
            else:
                check_refs(name, value, schemas, f"{at}/{key}")
    elif isinstance(node, list):
        for i, value in enumerate(node):
            check_refs(name, value, schemas, f"{at}/{i}")


def make_validators(schemas):
    """A validator per schema file, resolving relative $refs among the files (no network)."""
    base = SCHEMAS.as_uri() + "/"
    try:  # jsonschema >= 4.18
        from referencing import Registry, Resource
        from referencing.jsonschema import DRAFT202012

        registry = Registry().with_resources(
            (base + name, Resource.from_contents(schema, default_specification=DRAFT202012))
            for name, schema in schemas.items())
        return {name: Draft202012Validator({"$ref": base + name}, registry=registry) for name in schemas}
    except ImportError:  # jsonschema 4.10 (Debian 12): RefResolver with a store
        store = {base + name: schema for name, schema in schemas.items()}
        return {
            name: Draft202012Validator(schema, resolver=jsonschema.RefResolver(base + name, schema, store=store))
            for name, schema in schemas.items()
        }


def json_path(error):
    path = "$"
    for part in error.absolute_path:
        path += f"[{part}]" if isinstance(part, int) else f".{part}"
    return path


def extract_examples():
    """(line, block, kind, op, text) for every ```json block of PROTOCOL.md; block counts every fenced block."""
    examples = []
    lines = SPEC.read_text(encoding="utf-8").splitlines()
    block = 0
    i = 0
    while i < len(lines):
        fence = re.fullmatch(r"```(\S*)(.*)", lines[i].strip())
        if not fence:
            i += 1
            continue
        start = i + 1
        block += 1
        body = []
        i += 1
        while i < len(lines) and lines[i].strip() != "```":
            body.append(lines[i])
            i += 1
        if i == len(lines):
            fail(f"PROTOCOL.md:{start}", "fenced block never closed")
            break
        i += 1
        if fence.group(1) != "json":
            continue
        tag = fence.group(2).split()
        kind, op = (tag[0] if tag else None), (tag[1] if len(tag) > 1 else None)
        well_formed = (
            (kind in ("request", "reply", "bad-request") and len(tag) == 2 and op in OPS)
            or (kind == "error" and len(tag) <= 2 and (op is None or op in OPS))
            or (kind == "event" and len(tag) == 2 and op in EVENTS))
        if not well_formed:
            fail(f"PROTOCOL.md:{start}", f"```json block tagged {' '.join(tag)!r}: expected 'request OP', "
                                         f"'reply OP', 'error [OP]' or 'bad-request OP' with OP one of {', '.join(OPS)}, "
                                         f"or 'event NAME' with NAME one of {', '.join(EVENTS)}")
            continue
        examples.append((start, block, kind, op, "\n".join(body)))
    return examples


def main():
    if not SPEC.is_file():
        print(f"check_examples: {SPEC} is missing", file=sys.stderr)
        return 1
    schemas = load_schemas()
    for name, schema in schemas.items():
        check_refs(name, schema, schemas)
    expected = {f"{op}.{side}.json" for op in OPS for side in ("request", "reply")} | set(SHARED)
    for name in sorted(expected - schemas.keys()):
        fail("schemas/", f"{name} is missing")
    for name in sorted(schemas.keys() - expected):
        fail(f"schemas/{name}", "is no operation's request or reply schema, nor a shared one")
    if failures:
        return report(0)
    validators = make_validators(schemas)

    seen = {(kind, op): 0 for kind in ("request", "reply") for op in OPS}
    seen.update({("event", name): 0 for name in EVENTS})
    codes_seen = set()
    previous = None  # (request, op, line, block) of the last request or bad-request example
    examples = extract_examples()
    for line, block, kind, op, text in examples:
        where = f"PROTOCOL.md:{line}: {kind} {op or ''}".rstrip()
        try:
            message = strict_json(text)
        except ValueError as error:
            fail(where, f"not valid JSON: {error}")
            previous = None
            continue
        if kind == "event":
            schema = EVENTS[op]
        elif kind == "error":
            schema = "envelope.error.json"
        else:
            schema = f"{op}.{'reply' if kind == 'reply' else 'request'}.json"
        error = best_match(validators[schema].iter_errors(message))
        if kind == "bad-request":
            if error is None:
                fail(where, f"expected {schema} to refuse this request, but it validates")
        elif error is not None:
            fail(where, f"does not match {schema}: at {json_path(error)}: {error.message}")
        if kind in ("request", "reply", "event"):
            seen[(kind, op)] += 1
        if isinstance(message, dict):
            if kind in ("request", "bad-request") and message.get("op") != op:
                fail(where, f"\"op\" is {message.get('op')!r}, the tag says {op!r}")
            if kind == "error" and isinstance(message.get("error"), dict):
                codes_seen.add(message["error"].get("code"))
            if kind in ("reply", "error") and previous is not None and previous[3] == block - 1:
                if op is not None and op != previous[1]:
                    fail(where, f"follows a request of {previous[1]} (PROTOCOL.md:{previous[2]})")
                elif message.get("id") != previous[0].get("id", None):
                    fail(where, f"id {message.get('id')!r} does not echo the request's "
                                f"{previous[0].get('id', None)!r} (PROTOCOL.md:{previous[2]})")
        is_request = kind in ("request", "bad-request") and isinstance(message, dict)
        previous = (message, op, line, block) if is_request else None

    for (kind, op), count in seen.items():
        if count == 0:
            fail("PROTOCOL.md", f"no ```json {kind} {op}``` example")
    codes = schemas["envelope.error.json"].get("properties", {}).get("error", {}).get("properties", {}) \
        .get("code", {}).get("enum", [])
    for code in codes:
        if code not in codes_seen:
            fail("PROTOCOL.md", f"no ```json error``` example with the code {code!r}")
    return report(len(examples), len(schemas))


def report(examples, schema_count=None):
    if failures:
        for failure in failures:
            print(f"check_examples: {failure}", file=sys.stderr)
        print(f"check_examples: FAILED, {len(failures)} problem(s)", file=sys.stderr)
        return 1
    print(f"check_examples: {examples} examples in PROTOCOL.md match their {schema_count} schemas")
    return 0


if __name__ == "__main__":
    sys.exit(main())
