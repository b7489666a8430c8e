name: can_cycle_and_bus_off
description: >
  Motor_1's cycle doubles to 20 ms from 1 s to 3 s; then the emulated ECUs go bus-off from 4.5 s
  to 5.5 s and send nothing (diagnostics neither). The median interval follows the changed cycle
  (judged at +-50 %: the embedded bus is paced by Python, see can_stream), and a 500 ms receiver
  timeout counts one silence of Motor_1 and of Bremse_1 each around the bus-off, after which both
  come back.
scenario: short
duration_s: 8
set:
  # never faster than the wall clock: the bus-off is 1 s of sim time, and the receiver timeout counts wall
  # time on the bus; on a fast machine the lockstep graph ran ~2.7 times faster and the silence was 0.37 s
  plant.lockstep_max_real_time_factor: 1.0
faults:
  - {kind: can_cycle, target: Motor_1, start_s: 1, stop_s: 3, params: {factor: 2}}
  - {kind: can_bus_off, target: bus, start_s: 4.5, stop_s: 5.5}
checks:
  - Motor_1 cycle 20 ms ± 50 % (p50) from 1.8 s to 2.6 s
  - Motor_1 timeouts (500 ms) == 1 from 3.5 s to 7.5 s
  - Bremse_1 timeouts (500 ms) == 1 from 3.5 s to 7.5 s
  - Bremse_1 cycle 10 ms ± 100 % (p50) from 6.5 s
  - no node died
