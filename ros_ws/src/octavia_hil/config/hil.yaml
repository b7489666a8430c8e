# Parameters of the graph's nodes (ros__parameters form). scripts/run_hil.sh and hil.launch.py
# override clock_mode / scenario / run_dir / CAN bus per run.
/plant:
  ros__parameters:
    clock_mode: lockstep
    physics_rate_hz: 1000
    publish_rate_hz: 100
    lockstep_participants: [driver, clutch, shift]
    lockstep_timeout_s: 2.0
    command_timeout_s: 0.25
/driver:
  ros__parameters:
    scenario: default
/monitor:
  ros__parameters:
    run_dir: runs/launch
