name: short
description: A 12 s pull-away at 50 % pedal and a stop; used by the tests and quick checks.
duration_s: 12
channels:
  accelerator_pedal: [[0, 0], [1.0, 0], [1.5, 0.5], [8, 0.5], [8.5, 0]]
  brake_pedal: [[0, 0.3], [0.9, 0.3], [1.0, 0], [8.5, 0], [9, 0.4]]
