# Fuzzy gear-choice rules (nodes/shift/fuzzy.py: zero-order Sugeno, AND = min, weighted mean).
# Our own design (no source rule base): speed terms centred where the E-line map would be in each
# gear at light pedal (next gear ~1300 rpm: 22/35/48/61 km/h, vehicle_params.md), heavy-pedal
# consequents keep the engine near 3000-3600 rpm (speed per 1000 rpm 9.5/16.9/26.6/37.0/47.2 km/h).
# Membership functions: [a, b, c, d] trapezoids (mu 1 on [b, c]); .inf makes a shoulder.
inputs:
  vehicle_speed_km_h:
    v0:   [-.inf, -.inf, 5, 27]
    v27:  [5, 27, 27, 41]
    v41:  [27, 41, 41, 55]
    v55:  [41, 55, 55, 69]
    v69:  [55, 69, 69, 90]
    v90:  [69, 90, 90, 115]
    v115: [90, 115, 115, 145]
    v145: [115, 145, .inf, .inf]
  accelerator_pedal:
    light:  [-.inf, -.inf, 0.2, 0.5]
    medium: [0.2, 0.5, 0.5, 0.8]
    heavy:  [0.5, 0.8, .inf, .inf]
  pedal_rate_1_s:            # filtered d(pedal)/dt
    tip_in: [0.5, 1.5, .inf, .inf]
    steady: [-.inf, -.inf, 0.5, 1.5]
  longitudinal_accel_m_s2:
    braking: [-.inf, -.inf, -2.0, -1.0]
    cruise:  [-2.0, -1.0, .inf, .inf]
  lateral_accel_m_s2:
    corner_right: [-.inf, -.inf, -3.0, -2.0]
    straight:     [-3.0, -2.0, 2.0, 3.0]
    corner_left:  [2.0, 3.0, .inf, .inf]

outputs:
  gear: {default: 1.0}          # base gear from speed x pedal
  rate_offset: {default: 0.0}   # tip-in: half a gear lower (ready to accelerate)
  accel_offset: {default: 0.0}  # hard braking: downshift earlier (engine braking)
  hold: {default: 0.0}          # 1 = keep the gear (cornering)

rules:
  # light pedal: economy, near the E-line low end
  - {if: {vehicle_speed_km_h: v0, accelerator_pedal: light}, then: {gear: 1}}
  - {if: {vehicle_speed_km_h: v27, accelerator_pedal: light}, then: {gear: 2}}
  - {if: {vehicle_speed_km_h: v41, accelerator_pedal: light}, then: {gear: 3}}
  - {if: {vehicle_speed_km_h: v55, accelerator_pedal: light}, then: {gear: 4}}
  - {if: {vehicle_speed_km_h: v69, accelerator_pedal: light}, then: {gear: 5}}
  - {if: {vehicle_speed_km_h: v90, accelerator_pedal: light}, then: {gear: 5}}
  - {if: {vehicle_speed_km_h: v115, accelerator_pedal: light}, then: {gear: 5}}
  - {if: {vehicle_speed_km_h: v145, accelerator_pedal: light}, then: {gear: 5}}
  # medium pedal: about half a gear lower
  - {if: {vehicle_speed_km_h: v0, accelerator_pedal: medium}, then: {gear: 1}}
  - {if: {vehicle_speed_km_h: v27, accelerator_pedal: medium}, then: {gear: 2}}
  - {if: {vehicle_speed_km_h: v41, accelerator_pedal: medium}, then: {gear: 2.5}}
  - {if: {vehicle_speed_km_h: v55, accelerator_pedal: medium}, then: {gear: 3.5}}
  - {if: {vehicle_speed_km_h: v69, accelerator_pedal: medium}, then: {gear: 4}}
  - {if: {vehicle_speed_km_h: v90, accelerator_pedal: medium}, then: {gear: 5}}
  - {if: {vehicle_speed_km_h: v115, accelerator_pedal: medium}, then: {gear: 5}}
  - {if: {vehicle_speed_km_h: v145, accelerator_pedal: medium}, then: {gear: 5}}
  # heavy pedal: performance, full-pedal upshifts at 34 / 62 / 102.5 / 137.5 km/h
  # (3580 / 3670 / 3850 / 3720 rpm in the lower gear)
  - {if: {vehicle_speed_km_h: v0, accelerator_pedal: heavy}, then: {gear: 1}}
  - {if: {vehicle_speed_km_h: v27, accelerator_pedal: heavy}, then: {gear: 1.4}}
  - {if: {vehicle_speed_km_h: v41, accelerator_pedal: heavy}, then: {gear: 1.9}}
  - {if: {vehicle_speed_km_h: v55, accelerator_pedal: heavy}, then: {gear: 2.4}}
  - {if: {vehicle_speed_km_h: v69, accelerator_pedal: heavy}, then: {gear: 2.9}}
  - {if: {vehicle_speed_km_h: v90, accelerator_pedal: heavy}, then: {gear: 3.4}}
  - {if: {vehicle_speed_km_h: v115, accelerator_pedal: heavy}, then: {gear: 3.9}}
  - {if: {vehicle_speed_km_h: v145, accelerator_pedal: heavy}, then: {gear: 4.9}}
  # pedal rate, longitudinal and lateral acceleration
  - {if: {pedal_rate_1_s: tip_in}, then: {rate_offset: -0.5}}
  - {if: {pedal_rate_1_s: steady}, then: {rate_offset: 0.0}}
  - {if: {longitudinal_accel_m_s2: braking}, then: {accel_offset: -0.5}}
  - {if: {longitudinal_accel_m_s2: cruise}, then: {accel_offset: 0.0}}
  - {if: {lateral_accel_m_s2: corner_left}, then: {hold: 1.0}}
  - {if: {lateral_accel_m_s2: corner_right}, then: {hold: 1.0}}
  - {if: {lateral_accel_m_s2: straight}, then: {hold: 0.0}}

decision:
  gear_sum: [gear, rate_offset, accel_offset]
  hysteresis: 0.15        # leave the gear only when the crisp gear is 0.65 away from it
  hold_threshold: 0.5
