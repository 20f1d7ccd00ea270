# Beyond the study (docs/method.md section 8): a trailing locomotive pushes the train into the turnout.
# Paths are relative to this file; units SI.
name: pushing by a trailing locomotive on entering the 1:9 turnout
train: trains/virm_7_wagons_pushing_loc.yaml
track: tracks/turnout_1_9.yaml
speed: 11.1111                 # m/s = 40 km/h, docs/method.md section 6
braking_coefficient: 0.0       # no braking
traction_coefficient: 0.3      # traction force per locomotive wheelset / axle load (pushing)
wheel_rail_friction: 0.6       # dry rail adhesion limit, docs/method.md section 2 (0.6 reachable on dry rail)
coupler: scharfenberg          # scharfenberg | buffer_chain
assessment:
  flange_angle_deg: 65.0       # delta in Nadal's formula, worn wheel (study), docs/method.md section 4
  nadal_friction: 0.6          # mu_f in Nadal's formula, dry (study), docs/method.md section 4
quasistatic_map:
  speeds: [5.5556, 22.2222]    # m/s = 20 to 80 km/h (the study's maps reach 80 km/h)
  braking: [0.0, 0.6]          # braking coefficient range, docs/method.md section 2
  points: 200                  # per axis
simulation:                    # dynamic run (railmodel simulate)
  time_step: 0.001             # s, generalized-alpha; halving it changes max Y/Q < 3 % (docs/performance.md)
  duration: 10.0               # s simulated (the study's runs: about 10 s)
  output_rate: 500.0           # Hz, 2 ms samples: 26 samples span the 50 ms window
  start_position: 230.0        # m, leading wagon's front bogie pivot at t = 0: 20 m before the switch (s = 250 m),
                               # the whole train (about 200 m) on the approach
  effort_start:
    trigger: position          # the trailing locomotive pushes once the leading wagon enters the turnout
    vehicle: 0                 # leading wagon
    position: 250.0            # m, switch start = approach_length of tracks/turnout_1_9.yaml
    ramp_time: 0.5             # s, traction build-up
  settling_time: 0.5           # s recorded but not evaluated: the train starts on the straight approach, seated on the rails
  contact_damping: 0.2         # s/m, Hunt-Crossley factor of steel on steel (0.08-0.32 s/m, Hunt & Crossley 1975);
                               # the track's own damping is in the two-layer sections' pads and ballast
  normal_contact: kik_piotrowski  # hertz | kik_piotrowski: strip-wise non-Hertzian patches for the worn
                               # switch's conformal contact; one Hertz ellipse per zone chattered there
                               # (docs/validation.md, "The switch contact model")
  approach_normal_contact: hertz  # on the plain rails before the switch: one Hertz ellipse per zone (new profiles,
                               # non-conformal; a third of the strips' cost); turnout_braking moves < 0.6 %
                               # (docs/performance.md)
  track_model: co_running_two_layer  # rigid | co_running | co_running_two_layer: rails on pads over sleepers on
                               # ballast under each wheelset, fitted to the track's receptance (docs/track_data.md)
  y_q_window: 0.05             # s, Y/Q peaks shorter than 50 ms are ignored (docs/method.md section 7)
  derailment:
    lateral_margin: 0.01       # m beyond the flangeway clearance (first flange contact, about 6 mm for
                               # S1002 on 60E1): far more than the elastic approach at flange contact
                               # (< 1 mm); 10 mm up a 70 deg flange the wheel has risen to its flange tip
    lift_off_time: 0.05        # s without contact force on a wheel (as long as a counted Y/Q peak)
