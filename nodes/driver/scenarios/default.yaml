name: default
description: >
  Pull away in 1st, accelerate through the gears at 70 % pedal, cruise at 90 km/h (speed
  tracking), coast with the foot off, brake to a stop and wait.
duration_s: 75
channels:
  accelerator_pedal: [[0, 0], [2.0, 0], [3.0, 0.7], [30, 0.7], [30.5, 0.3], [42, 0.3], [42.5, 0]]
  brake_pedal: [[0, 0.3], [1.8, 0.3], [2.0, 0], [55, 0], [56, 0.35], [75, 0.35]]
  target_speed_km_h: [[0, null], [30, null], [30.5, 90], [42, 90], [42.01, null]]
  steering_wheel_angle_rad: [[0, 0]]
  road_grade_rad: [[0, 0]]
