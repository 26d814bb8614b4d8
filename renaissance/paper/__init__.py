"""The paper's wing: what belongs to "Renaissance Robot" (Tan, Senanayake, Ramos) and to no other
task. Its numbers (``numbers``: ``numbers.RETRAINED``), its four RL sections'
configs and own protocol (``configs``), their records (``sections``), its claims (``claims``), the
MNIST proof of concept (``mnist``), the one-shot and kinematics analyses, the method's figures, the
pre-registration and its answer, the compute estimate, and the standard cells of its notebooks.

It imports the generic package; no generic module imports it (``docs/layout.md``;
tests/test_layers.py). Importing it registers the four sections with ``renaissance.rl.tasks``."""
from renaissance.paper import configs  # noqa: F401  (registers the paper's sections with renaissance.rl.tasks)
