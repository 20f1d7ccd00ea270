# Virtual test of running safety under longitudinal compressive force (railmodel lcf, docs/method.md
# section 12): the VIRM-like wagon with buffers and chain, between two reference wagons, compressed by a
# braking vehicle ahead and a pushing locomotive behind through an S-curve of R 150 m. EN 15839 derives its
# assessment from UIC 530-2 (ERRI B12 tests); their layout, consist, speed and limits could not be read in
# a public source (docs/freight_data.md, D2), so every value here says where it comes from instead.
# Paths are relative to this file; units SI.
name: LCF test, VIRM-like wagon, S-curve R 150 m
train: trains/lcf_virm_wagon.yaml
track: tracks/s_curve_r150.yaml
speed: 5.5556                  # m/s = 20 km/h: a low speed, as a propelling or braking movement through a
                               # crossover (the standard's test speed is not public)
braking_coefficient: 0.1       # set by railmodel lcf for each compressive force (force / weight of the braking vehicle)
traction_coefficient: 0.1      # set by railmodel lcf (force / weight of the pushing locomotive)
wheel_rail_friction: 0.6       # dry rail, as the other scenarios: the vehicles at the ends can hold or push up to
                               # 0.6 x 88 t x g = 518 kN
coupler: buffer_chain          # scharfenberg | buffer_chain
assessment:
  flange_angle_deg: 65.0       # delta in Nadal's formula, worn wheel (study), docs/method.md section 4
  nadal_friction: 0.6          # mu_f in Nadal's formula, dry (study), docs/method.md section 4
quasistatic_map:
  speeds: [1.3889, 8.3333]     # m/s = 5 to 30 km/h
  braking: [0.0, 0.6]          # braking coefficient range
  points: 50                   # per axis
simulation:
  time_step: 0.001             # s, generalized-alpha, as the other scenarios
  duration: 23.0               # s: the wagon under test from 32 m before the S-curve until its rear has left it
  output_rate: 500.0           # Hz, 2 ms samples: 26 samples span the 50 ms window
  start_position: 169.78       # m, front bogie pivot of the braking vehicle: the wagon under test centred at
                               # s = 105 m, and every vehicle in full on the straight before the first arc
                               # (s = 150 m), where the settling lets them stretch freely
  effort_start:
    trigger: time
    time: 0.3                  # s, after the start-up transients of the settled consist
    ramp_time: 2.0             # s, the compressive force builds up before the wagon under test reaches the S-curve (5.7 s)
    signal_speed: 250.0        # m/s, 250-280 m/s with acceleration valves (docs/freight_data.md E); needed: two vehicles exert an effort
  settling_time: 1.0           # s recorded but not evaluated
  contact_damping: 0.2         # s/m, Hunt-Crossley factor of steel on steel (0.08-0.32 s/m, Hunt & Crossley 1975);
                               # the track's own damping is in the two-layer sections' pads and ballast
  normal_contact: hertz        # hertz | kik_piotrowski: one Hertz ellipse per zone (plain rails; the
                               # turnout scenarios take kik_piotrowski for the worn switch, docs/contact_mechanics.md)
  track_model: co_running_two_layer  # rigid | co_running | co_running_two_layer: rails on pads over sleepers on
                               # ballast under each wheelset, fitted to the track's receptance (docs/track_data.md)
  y_q_window: 0.05             # s, Y/Q peaks shorter than 50 ms are ignored (docs/method.md section 7)
  derailment:
    lateral_margin: 0.01       # m beyond the flangeway clearance, as the other scenarios
    lift_off_time: 0.05        # s without contact force on a wheel
  detailed_vehicles: 3         # the wagon under test and its two reference wagons in full
  first_detailed_vehicle: 1    # the braking vehicle and the pushing locomotive run longitudinally
lcf:
  vehicle_under_test: 2        # the middle wagon
  force_max: 500000.0          # N, 500 kN: below what the vehicles at the ends can hold or push (518 kN) and what
                               # the buffers carry within their stroke (750 kN, couplers/buffer_chain.yaml)
  tolerance: 10000.0           # N, the endurable force to 10 kN
  y_q_limit: 1.2               # EN 14363's limit of the derailment quotient at low speed in small radii (the
                               # flange-climbing test on twisted track); the LCF test's own limit is not public
  unloading_limit: 0.6         # EN 14363's limit of the wheel unloading, dQ/Q0 (railmodel.evaluation.UNLOADING_LIMIT)
