# NEDC (New European Driving Cycle): 4 x ECE-15 elementary urban cycle (UDC) + 1 EUDC.
# Transcribed by us from the segment tables of UN ECE Regulation No. 83, Annex 4a, Appendix 1
# (elementary urban cycle, table "Operating cycle on the chassis dynamometer (Part One)") and the
# EUDC table (Part Two); the same tables are in UN ECE R101 Annex 7. Each row: operation,
# duration [s], speed at start and end [km/h] (speed linear in between). "gear change" rows keep
# the speed, except the one before the last urban deceleration (35 -> 32 km/h over 2 s, per the
# table's -0.86 m/s^2 deceleration from 32 km/h). Published totals for a check: UDC 195 s,
# 1.013 km each; EUDC 400 s, 6.955 km, max 120 km/h; NEDC 1180 s, 11.007 km.
name: NEDC
source: UN ECE R83 Annex 4a Appendix 1 (Part One, UDC) and Part Two (EUDC); also UN ECE R101
repeat_udc: 4
udc:   # [operation, duration_s, start_km_h, end_km_h]
  - [idle, 11, 0, 0]
  - [accel, 4, 0, 15]
  - [steady, 8, 15, 15]
  - [decel, 2, 15, 10]
  - [decel clutch disengaged, 3, 10, 0]
  - [idle, 21, 0, 0]
  - [accel, 5, 0, 15]
  - [gear change, 2, 15, 15]
  - [accel, 5, 15, 32]
  - [steady, 24, 32, 32]
  - [decel, 8, 32, 10]
  - [decel clutch disengaged, 3, 10, 0]
  - [idle, 21, 0, 0]
  - [accel, 5, 0, 15]
  - [gear change, 2, 15, 15]
  - [accel, 9, 15, 35]
  - [gear change, 2, 35, 35]
  - [accel, 8, 35, 50]
  - [steady, 12, 50, 50]
  - [decel, 8, 50, 35]
  - [steady, 13, 35, 35]
  - [gear change, 2, 35, 32]
  - [decel, 7, 32, 10]
  - [decel clutch disengaged, 3, 10, 0]
  - [idle, 7, 0, 0]
eudc:
  - [idle, 20, 0, 0]
  - [accel, 5, 0, 15]
  - [gear change, 2, 15, 15]
  - [accel, 9, 15, 35]
  - [gear change, 2, 35, 35]
  - [accel, 8, 35, 50]
  - [gear change, 2, 50, 50]
  - [accel, 13, 50, 70]
  - [steady, 50, 70, 70]
  - [decel, 8, 70, 50]
  - [steady, 69, 50, 50]
  - [accel, 13, 50, 70]
  - [steady, 50, 70, 70]
  - [accel, 35, 70, 100]
  - [steady, 30, 100, 100]
  - [accel, 20, 100, 120]
  - [steady, 10, 120, 120]
  - [decel, 16, 120, 80]
  - [decel, 8, 80, 50]
  - [decel clutch disengaged, 10, 50, 0]
  - [idle, 20, 0, 0]
