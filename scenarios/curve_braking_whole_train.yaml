# Whole-train braking while curving in the 260 m curve: the study's case A (docs/method.md section 7)
# with every vehicle braking, the brake signal travelling along the train (docs/method.md section 8).
# Paths are relative to this file; units SI.
name: whole-train braking while curving in the 260 m curve
train: trains/virm_loc_7_wagons_all_braked.yaml
track: tracks/curve_r260.yaml
speed: 11.1111                 # m/s = 40 km/h, docs/method.md section 6
braking_coefficient: 0.15      # braking force per wheelset / axle load of every vehicle: about 1.5 m/s^2, a
                               # passenger train's service braking
traction_coefficient: 0.0      # no traction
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
  start_position: 530.0        # m, locomotive front bogie pivot at t = 0: the whole train (about 200 m)
                               # already in the arc (from s = 310 m) of tracks/curve_r260.yaml
  effort_start:
    trigger: time              # braking once the start-up transients have died out (docs/method.md section 7)
    time: 2.0                  # s
    ramp_time: 0.5             # s, the locomotive's brake build-up (its YAML has no brake block; the wagons': 4 s)
    signal_speed: 250.0        # m/s, the air brake's signal along the train from the locomotive (250-280 m/s with the distributors' acceleration valves, docs/freight_data.md E)
  settling_time: 1.5           # s recorded but not evaluated: the wheelsets find their quasi-static curving position, before braking at 2 s;
                               # carbodies and bogie frames start in their quasi-static curving deflection (railmodel/model/settling.py):
                               # 8-vehicle train, 40 km/h, no braking: carbody sway 1.5-4 s +-1.2 to 5.2 mm instead of +-17 to 19 mm,
                               # leading outer wheel Y/Q +-0.010 instead of +-0.043
  contact_damping: 0.2         # s/m, Hunt-Crossley factor of steel on steel (0.08-0.32 s/m, Hunt & Crossley 1975);
                               # the track's own damping is in the two-layer sections' pads and ballast
  normal_contact: hertz        # hertz | kik_piotrowski: one Hertz ellipse per zone (plain rails; the
                               # turnout scenarios take kik_piotrowski for the worn switch, docs/contact_mechanics.md)
  track_model: co_running_two_layer  # rigid | co_running | co_running_two_layer: rails on pads over sleepers on
                               # ballast under each wheelset, fitted to the track's receptance (docs/track_data.md)
  y_q_window: 0.05             # s, Y/Q peaks shorter than 50 ms are ignored (docs/method.md section 7)
  derailment:
    lateral_margin: 0.01       # m beyond the flangeway clearance (first flange contact, about 6 mm for
                               # S1002 on 60E1): far more than the elastic approach at flange contact
                               # (< 1 mm); 10 mm up a 70 deg flange the wheel has risen to its flange tip
    lift_off_time: 0.05        # s without contact force on a wheel (as long as a counted Y/Q peak)
