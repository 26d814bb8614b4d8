"""Analysis: per-seed tests (``stat_tests``, ``power``), the verdict rule (``verdicts``, ``labels``),
a claim and its family (``claim``), summaries over seeds, tables (``report``), figures (``plots``,
``render``), behaviour beside returns (``behaviour``) and a section's standard view (``section``).

May import ``renaissance.sweeps``, ``renaissance.rl`` and ``renaissance.fusion``; never the paper's
wing (``renaissance.paper`` builds on this, not the other way round).
"""
