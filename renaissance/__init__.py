"""renaissance: optimal transport policy fusion (Tan, Senanayake, Ramos), reproduced.

Layers, each importing only those before it:

- ``fusion``: OT alignment and averaging of MLPs, pure tensor math;
- ``policies``: the SB3 adapter (``fuse_policies``), observation-normalisation folding;
- ``training``: SB3's PPO on the project's exact fast path (``learn``);
- ``protocol``: the paper's RL protocol (parents, five arms, evaluation), filesystem-free;
- ``sweep``: jobs, the results cache, local pool and Dask executors;
- ``summaries`` (tables over seeds), ``render`` (frames), ``report`` (figures), ``bench``;
- notebooks use all of the above. ``mnist`` is the proof of concept; ``envs`` (task
  variants as gymnasium ids) stands apart; ``tasks`` holds one config per section.
"""

__version__ = "0.2.0"
