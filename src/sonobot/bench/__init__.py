"""Benchmarks (``sonobot bench NAME``), a layer above what they time: ``sim`` (physics, render,
reset), ``ultrasound`` (B-mode frame, MI), ``env`` (env steps per second), ``sr`` (the state
encoder) and ``safety`` (the force limit under random actions). Each module provides
``add_arguments(parser)`` and ``run(args)``; no lower layer imports this package."""
