#!/usr/bin/python3
"""Holds real striderd traffic against proto/schemas/.

Reads a log written by tests/server/striderd_test.cpp (STRIDER_TRAFFIC_LOG): one JSON object per line,
{"transport", "kind", "op", "message"}, kind "reply" (op: the request's operation, or null when the
test sent raw text) or "event". Checks each reply of a known operation against OP.reply.json when ok
and envelope.error.json when not, an unattributed reply against envelope.error.json when it is an
error, and each event against its schema; and that the log holds a successful reply of every
operation over both transports, and both kinds of event. Exits 1, naming each failure.

    check_traffic.py LOG
"""

import json
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import check_examples as spec  # noqa: E402  (the schemas and their validators)

EVENT_SCHEMAS = {"frame": "stream.frame.json", "stream.closed": "stream.closed.json"}
TRANSPORTS = ("tcp", "websocket")


def main(argv):
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    log = pathlib.Path(argv[1])
    if not log.is_file():
        print(f"check_traffic: no traffic log {log}: run the striderd tests first", file=sys.stderr)
        return 1
    validators = spec.make_validators(spec.load_schemas())
    failures = []
    answered = {(transport, op): 0 for transport in TRANSPORTS for op in spec.OPS}
    events = {name: 0 for name in EVENT_SCHEMAS}
    checked = 0
    for number, line in enumerate(log.read_text(encoding="utf-8").splitlines(), 1):
        entry = json.loads(line)
        message, op = entry["message"], entry["op"]
        if entry["kind"] == "event":
            schema = EVENT_SCHEMAS.get(message.get("event"))
            if schema is None:
                failures.append(f"line {number}: unknown event {message.get('event')!r}")
                continue
            events[message["event"]] += 1
        elif message.get("ok") is True:
            if op is None:
                continue  # a reply to raw text: its operation is not known here
            schema = f"{op}.reply.json"
            answered[(entry["transport"], op)] = answered.get((entry["transport"], op), 0) + 1
        else:
            schema = "envelope.error.json"
        if schema not in validators:
            failures.append(f"line {number}: no schema {schema}")
            continue
        error = spec.best_match(validators[schema].iter_errors(message))
        checked += 1
        if error is not None:
            failures.append(f"line {number} ({entry['transport']}): does not match {schema}: "
                            f"at {spec.json_path(error)}: {error.message}")
    for (transport, op), count in answered.items():
        if count == 0:
            failures.append(f"no successful {op} reply over {transport} in the traffic")
    for name, count in events.items():
        if count == 0:
            failures.append(f"no {name} event in the traffic")
    for failure in failures[:50]:
        print(f"check_traffic: {failure}", file=sys.stderr)
    if failures:
        print(f"check_traffic: FAILED, {len(failures)} problem(s)", file=sys.stderr)
        return 1
    print(f"check_traffic: {checked} messages of real traffic match the schemas")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
