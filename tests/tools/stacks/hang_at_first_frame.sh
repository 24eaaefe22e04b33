#!/bin/sh
# A stack that greets, then never answers a frame.
read -r hello
echo '{"type": "hello", "protocol": 1, "name": "hangs"}'
read -r frame
exec sleep 600
