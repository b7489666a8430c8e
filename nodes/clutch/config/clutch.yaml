# Clutch controller parameters: the controller's BELIEF about the hardware plus its fixed
# thresholds. The plant (nodes/plant) owns the true hardware; the two may differ (touch-point
# drift from facing wear is estimated on line, see touch_point.py). SI units unless named.
clutch:
  # Belief = the nominal (as-built) hardware, i.e. the plant's nodes/plant/config/octavia.yaml
  # values without wear; the touch-point drift is what the controller adapts on line.
  friction:
    faces: 2                    # n: single dry plate, two friction interfaces
    # R_S = 2(R_z^3 - R_w^3) / (3(R_z^2 - R_w^2)) (seed 001) for the example disc
    # r_i 62.98 mm, r_o 87.21 mm (Hindawi 2013 clutch contact paper, vehicle_params.md) = 75.75 mm
    mean_radius_m: 0.07575
    mu_static: 0.35             # mu0, organic facings 0.30-0.45 (vehicle_params.md)
    mu_slip_exponent_s: 0.0005  # b in mu0*e^(b|w|), nominal value of the plant config
  clamp_force:
    # F_n over lift below the touch point (lift = touch point - travel); nominal characteristic
    # of the plant config (diaphragm plateau + progressive cushion spring, 5730 N closed:
    # n*F*R_S*mu0 = 304 Nm = 1.4 x the 217 Nm engine peak).
    touch_point_mm: 7.0
    lift_mm: [0.0, 0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0]
    force_n: [0.0, 400.0, 1000.0, 2200.0, 3300.0, 4200.0, 4900.0, 5400.0, 5730.0]
  actuator:
    time_constant_s: 0.02       # electro-hydraulic release actuator (plant config value)
    max_rate_mm_s: 100.0        # full 10 mm stroke in 0.1 s (plant config value)
    min_travel_mm: 0.0          # end stop: closed
    max_travel_mm: 10.0         # end stop: fully released
  engine:
    inertia_kg_m2: 0.2147       # J_M, FC_CI67_emis.m (vehicle_params.md)
    idle_speed_rad_s: 94.25     # 900 rpm (ORNL map)
  control:
    control_period_s: 0.01      # controllers run at 100 Hz
    open_travel_mm: 9.5         # commanded when opening (2.5 mm past the nominal touch point)
    open_margin_mm: 0.5         # is_open once travel >= touch point estimate + this
    approach_margin_mm: 0.8     # fast approach stops this far before the touch point
    approach_rate_mm_s: 10.0    # then creeps onto the touch point at this rate
    speed_loop_time_constant_s: 0.12  # slip control: engine-speed error decays with this
    speed_integral_time_s: 0.4        # integral action: absorbs touch-point / friction belief errors
    speed_integral_limit_nm: 80.0     # anti-windup bound of the integral torque
    torque_fall_rate_factor: 1.5      # commanded M_K may fall this many times faster than it rises
                                      # (1.5: the lock-up hand-over of the engine inertia torque stays gentle)
    min_torque_ref_nm: 20.0     # floor of the engine torque that scales the rise rate
    anti_stall_speed_rad_s: 62.8      # 600 rpm: open whatever shift says
    anti_stall_recover_speed_rad_s: 83.8  # 800 rpm: resume normal logic
    lock_min_input_speed_rad_s: 78.5  # 750 rpm: lock only once the input shaft turns this fast;
                                      # closing with a gear in below it runs the drive-away logic
    lock_slip_epsilon_rad_s: 3.0      # lock-up slip law dw/dt = -(w + eps)/tau reaches 0 in finite time
    locked_slip_rad_s: 0.5      # |slip| below this = locked
    close_rate_mm_s: 30.0       # after lock: travel ramps to 0 at this rate (torque unaffected)
    closed_travel_mm: 0.05      # travel at or below this = closed
    shift_close_time_constant_s: 0.12 # torque-matched closing after a gear change
    pedal_drive_threshold: 0.02 # pedal above this starts a drive-away
    pedal_rate_time_constant_s: 0.05  # low-pass on the differentiated pedal
    speed_derivative_time_constant_s: 0.05  # low-pass on the input-shaft speed and its derivative
    creep_enabled: false
    creep_torque_nm: 12.0       # clutch torque target while creeping at zero pedal
    max_engagement_time_s: 3.0  # drive-away: engagement start -> lock-up
    flare_guard_speed_rad_s: 440.0  # 4200 rpm: above it the torque rise limit is lifted, the slip law
                                    # alone holds the engine (a fast full pedal must not flare it to the
                                    # governor; found in the full-pedal graph run at 4465 rpm)
    stall_guard_speed_rad_s: 73.3   # 700 rpm, between anti-stall (600) and its recovery (800): below it the
                                    # clutch torque may fall at once, not at the rise-rate-bound pace (a weak
                                    # pedal's small rise rate let a heavy car on a grade pull the engine down
                                    # to anti-stall: robustness suite)
    launch_torque_intervention: true  # drive-away: the engine gets only the torque the slip law needs
                                      # (a pedal limit on /clutch/command; drive_away.py)
    intervention_torque_margin_nm: 5.0      # above the torque the engine equation asks for
    intervention_release_time_s: 0.75       # after lock-up the limit returns to the driver's pedal along a raised
                                            # cosine this long: two periods of the 2.7 Hz shuffle mode (metrics.py)
    lock_torque_floor: true                 # and the engine keeps at least the torque it gave at lock-up, as a floor
                                            # fading along the same raised cosine: a car that drags the engine
                                            # over idle after lock-up otherwise loses the idle governor's torque
                                            # within ~0.25 s, a step into the shuffle mode (robustness suite)
    lock_floor_fade_rate_per_s: 0.5         # the floor's excess over the engine's pedal fades along a raised cosine
                                            # this steep at most (pedal /s): a large excess slowly, a small one fast
                                            # (the first value tried, from two cases of the suite; fading the floor
                                            # itself over 0.75 s left six 35 % launches ringing at 77-92 Nm)
    lock_capacity_guard: true               # after lock-up the limit stays under the pedal that gives the torque the
                                            # closed clutch carries (believed capacity x learnt friction), as an AMT
                                            # limits the engine to its clutch: a hot, weak clutch (mu0 x0.6) at 95 %
                                            # pedal on 12 % slipped again as the torque rose with speed, the engine
                                            # raced to 3,000 rpm and locked a second time (robustness suite)
    launch_speed_ceiling_rad_s: 366.5       # 3500 rpm: until lock-up the intervention holds the engine below it,
                                            # under the 3982 rpm maximum-power speed (ORNL map; an AMT launches a
                                            # diesel well below it). Found by the robustness suite: a weak clutch
                                            # (mu -31 %, touch point -1.5 mm) let the launch flare to 4457 rpm
    # Lock-up time guard (drive_away.py): from lock_guard_start_s after the pedal press, a launch whose
    # lock-up, predicted from the slip and the input shaft's acceleration, comes later than
    # lock_guard_goal_s moves its speed target at lock_guard_rate_rad_s2 towards the hold speed, from either
    # side. Below the 900 rpm idle speed the engine's idle governor adds torque whatever the pedal: a weak
    # pedal that holds the engine just under idle on a grade gets the torque to pull away. Chosen from the
    # 3 s lock-up requirement (goal 2.5 s: the lock-up phase takes ~0.5 s more), not fitted.
    lock_guard_start_s: 1.0
    lock_guard_goal_s: 2.5
    lock_guard_rate_rad_s2: 30.0            # ~290 rpm/s
    lock_guard_hold_speed_rad_s: 90.0       # 860 rpm: under idle (900) by 4 rad/s of speed-loop ripple, where the
                                            # governor's torque is near its best (ORNL map, governor at its 0.6:
                                            # 51 Nm at 812 rpm, 54 at 850, 57 at 899). It was a floor of 812 rpm
                                            # that only lowered targets, while the table's own target at 15 % pedal
                                            # is ~820 rpm: 18 cars on 10-12 % that can climb never locked up
                                            # (robustness suite; 860 and 879 rpm did the same there)
    lock_guard_max_target_rad_s: 104.7      # 1000 rpm: only a target near idle is moved; above it the pedal's
                                            # torque grows with speed (ORNL map: at 55 % pedal 58 Nm at 900 rpm,
                                            # 81 Nm at 1300) and a lower target would slow the launch
    lock_guard_max_pedal: 0.5               # the idle governor only adds torque where it asks for more than the
                                            # pedal: its believed authority (the plant's is an assumed 0.6)
    lock_guard_boost: true
    lock_guard_stuck_s: 6.0                 # a firm pedal (lock_guard_max_pedal or more) whose lock-up is predicted
                                            # later than this (the car barely moves) moves its target up, at the same
                                            # rate, towards the boost speed, if the clutch carries the pedal's torque
                                            # there closed (learnt friction). 4.5 s gave the same shares
    lock_guard_boost_speed_rad_s: 167.6     # 1600 rpm: full-load torque 201 Nm, 94 % of the 215 Nm peak (ORNL map);
                                            # at 55 % pedal 103 Nm where the table's ~860 rpm target gives 57. Three cars
                                            # on 11-12 % that could climb never locked up (robustness suite; 1800 rpm
                                            # gave the same shares, 1400 rpm one oscillation and two jerk cases fewer)
    lock_guard_lock_slip_factor: 0.5        # any late launch: LOCK_UP begins at half the table's slip (at 95 %
                                            # pedal the table's 40-45 rad/s made the lock-up phase 0.7-1.3 s)
  touch_point:
    torque_threshold_nm: 3.0    # M_K estimate (M_nap - J_M dw/dt) that counts as "touching"
    confirm_samples: 3          # consecutive samples above the threshold
    gain: 0.6                   # first-order filter gain per detected engagement
    max_drift_mm: 2.5           # estimate kept within nominal +- this
  # Friction adaptation (drive_away.py): a hot or glazed facing transmits less than the believed mu, a new
  # one more (robustness suite: mu0 +-25 %, hot -20 %). While the clutch slips with torque on it, the M_K
  # estimate over the believed torque at the measured travel is filtered into a scale on the believed
  # F_n(alpha)*mu, which the travel setpoint then uses. Reset to 1 at each pedal press.
  friction_adaptation:
    time_constant_s: 0.2        # a few control samples of averaging; the estimate is a difference of signals
    min_torque_nm: 15.0         # near the kiss point the ratio of small torques is noise
    min_slip_rad_s: 10.0        # the estimate M_nap - J_M dw/dt is the clutch torque only while it slips
    min_scale: 0.5
    max_scale: 1.5
  # Engine torque adaptation (drive_away.py): an engine weaker than the believed map (robustness suite:
  # full load -10 %) gave the launch intervention's pedal limit 0.9 of the torque it asked for; the
  # engine sagged under the speed reference, the slip law lowered M_K*, the intervention lowered the
  # engine's torque after it, and a 1,950 kg car at 95 % on 12 % rolled back after 6 s (corner199).
  # In slip control and lock-up (the shift controller's torque cuts elsewhere would read as a weak engine),
  # while the engine runs clear of its idle governor at a pedal that gives torque, its reported torque
  # is inverted through the believed law M_mot + p (s M_full - M_mot) into s, filtered.
  engine_adaptation:
    time_constant_s: 0.3        # several times the engine's torque lag
    torque_lag_s: 0.05          # believed: injection + manifold filling (the plant's value, assumed there too)
    min_pedal: 0.1
    min_speed_above_idle_rad_s: 10.0  # ~100 rpm over idle: the governor's P part is then negative
    governor_max_pedal: 0.6     # believed idle-governor authority: above it the pedal sets the torque
    min_scale: 0.7
    max_scale: 1.3
