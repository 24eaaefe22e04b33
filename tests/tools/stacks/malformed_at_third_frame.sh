#!/bin/sh
# A stack that believes in nothing for two frames, then answers what is not JSON.
read -r hello
echo '{"type": "hello", "protocol": 1, "name": "malformed"}'
for index in 0 1; do
  read -r frame
  echo '{"type": "belief", "index": '$index', "objects": [], "facts": ["handempty"]}'
done
read -r frame
echo 'belief: nothing {'
read -r more
