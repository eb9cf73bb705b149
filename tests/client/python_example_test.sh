#!/usr/bin/env bash
# python_example_test.sh STRIDERD EXAMPLE: runs the Python client example (python3-websockets) against
# a striderd on free ports and checks what it prints.
set -euo pipefail
source "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/striderd.sh"
start_striderd "$1"
/usr/bin/python3 "$2" 127.0.0.1 "$http_port" 10 | tee "$work/printed"
grep -q "^ik.solve: reached True" "$work/printed"
grep -q "^  l_elbow" "$work/printed"
grep -q "^frame 9 at 0.300 s: " "$work/printed"
grep -q "^stream closed: finished, 10 sent, 0 dropped" "$work/printed"
