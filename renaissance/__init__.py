"""renaissance: optimal transport policy fusion (Tan, Senanayake, Ramos), reproduced.

The generic package fuses MLPs (``fusion``), adapts them to SB3 (``policies``), trains a task's
parents and arms (``protocol``, ``population``, ``sweep``) and shows any task's section
(``section``, ``claim``); ``renaissance.paper`` is the paper's own wing. Its layering is stated
once, in the README ("Layout"), and ``tests/test_layers.py`` holds the code to it.
"""

__version__ = "0.3.0"
