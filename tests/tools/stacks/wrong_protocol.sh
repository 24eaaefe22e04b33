#!/bin/sh
# A stack that speaks a protocol the harness does not.
read -r hello
echo '{"type": "hello", "protocol": 99, "name": "future"}'
read -r more
