#!/bin/sh
# A stack that greets, then dies on the first frame.
read -r hello
echo '{"type": "hello", "protocol": 1, "name": "crashes"}'
read -r frame
exit 3
