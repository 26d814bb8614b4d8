"""renaissance: optimal transport policy fusion (Tan, Senanayake, Ramos), reproduced.

Layers, each importing only those before it: ``fusion`` (tensor math) <- ``policies`` (SB3
adapter) <- ``experiment`` (the RL protocol) <- notebooks; ``mnist`` is the proof of concept;
``envs`` (task variants) stands apart.
"""

__version__ = "0.1.0"
