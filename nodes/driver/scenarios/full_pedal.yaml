name: full_pedal
description: Full pedal from standstill until 5th gear (the shift controller's 1-2-3-4-5 check), then lift off.
duration_s: 70
channels:
  accelerator_pedal: [[0, 0], [1.0, 0], [1.5, 1.0], [65, 1.0], [65.5, 0]]   # 2 /s, as the clutch table is validated
  brake_pedal: [[0, 0.3], [0.9, 0.3], [1.0, 0]]
