name: can_integrity_faults
description: >
  Two integrity faults from 2 s to 3 s: Bremse_5 goes out with its XOR checksum byte inverted, and
  Bremse_1's alive counter freezes at 7. The receiver's view (the DBC decoder on the tap's recording)
  finds the bad checksums and the counter jumps inside the fault's window and none well after it.
  Margins of 1-2 s: the bridge applies faults at the sim time of its latest plant state, which lags
  the tap's under load (see can_stream).
scenario: short
duration_s: 8
set:
  # never faster than the wall clock: Bremse_5 goes out every 20 ms of wall time, and on a fast machine
  # the lockstep graph ran ~2.7 times real time, so the 1 s (sim) fault covered 18 frames, not ~50
  plant.lockstep_max_real_time_factor: 1.0
faults:
  - {kind: can_corrupt_checksum, target: Bremse_5, start_s: 2, stop_s: 3}
  - {kind: can_corrupt_counter, target: Bremse_1, start_s: 2, stop_s: 3, params: {value: 7}}
checks:
  - Bremse_5 checksum errors >= 20 from 1 s to 5 s
  - Bremse_5 checksum valid from 5.5 s
  - Bremse_1 counter jumps >= 20 from 1 s to 5 s
  - Bremse_1 counter continuous from 5.5 s
  - no node died
