# expect: :2: a scene must be a YAML mapping
- just
- a list
