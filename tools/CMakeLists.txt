# The scenecheck command line and the harness that wires sim -> perception -> kb -> metrics.
# (Filled in below as the harness lands.)
