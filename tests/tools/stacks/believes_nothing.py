#!/usr/bin/python3
"""A stack that reads nothing and believes in nothing: the protocol's round trip alone."""
import json
import sys

for line in sys.stdin:
    message = json.loads(line)
    if message["type"] == "hello":
        answer = {"type": "hello", "protocol": 1, "name": "believes_nothing"}
    elif message["type"] == "bye":
        break
    else:
        answer = {"type": "belief", "index": message.get("index", -1), "compute_ms": 0.0,
                  "objects": [], "facts": ["handempty"]}
    sys.stdout.write(json.dumps(answer) + "\n")
    sys.stdout.flush()
